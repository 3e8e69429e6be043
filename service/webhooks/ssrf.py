"""The SSRF guard of webhook URLs: which URLs may be registered and which addresses reached.

A webhook URL is supplied by an admin but fetched by the server, inside the factory
network: without a guard it reaches the metadata service (169.254.169.254), the database
port on loopback, or any private host. The rules:

* ``http`` and ``https`` only, a host name or address, no credentials in the URL;
* the host is resolved **at every attempt**, and every address is checked before it is
  used; the request then connects to that checked address (never resolving the name a
  second time), with the name in the ``Host`` header and, for https, as TLS SNI and the
  certificate's name — a DNS answer that changes between the check and the connect (DNS
  rebinding) cannot redirect it;
* addresses that are not globally routable — loopback, link-local, private (RFC 1918,
  fc00::/7), shared (100.64/10), reserved, and IPv6 forms that embed such an IPv4
  (``::ffff:a.b.c.d``, 6to4, NAT64 ``64:ff9b::/96``) — are refused unless
  ``JAWQC_WEBHOOK_ALLOW`` lists them (a CIDR that contains the address, or the URL's host
  name; ``.plant.local`` matches every name under it); the unspecified address and
  multicast are refused always.

The caller (:mod:`service.webhooks.delivery`) adds the transport rules: no redirects
followed, short timeouts, a cap on the response read.
"""

from __future__ import annotations

import ipaddress
import socket
from collections.abc import Callable
from dataclasses import dataclass
from urllib.parse import urlsplit

__all__ = [
    "AddressRefused",
    "AllowList",
    "IPAddress",
    "Resolver",
    "Target",
    "check_url",
    "parse_url",
    "refusal",
    "resolve",
    "resolve_checked",
]

IPAddress = ipaddress.IPv4Address | ipaddress.IPv6Address
IPNetwork = ipaddress.IPv4Network | ipaddress.IPv6Network
#: host name, port -> the addresses it resolves to (text form), in the resolver's order
Resolver = Callable[[str, int], list[str]]

_NAT64 = ipaddress.IPv6Network("64:ff9b::/96")
_SHARED = ipaddress.IPv4Network("100.64.0.0/10")
_MAX_URL = 2000


class AddressRefused(ValueError):
    """A webhook URL, or an address its host resolves to, may not be reached (``reason``)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


@dataclass(frozen=True, slots=True)
class AllowList:
    """What ``JAWQC_WEBHOOK_ALLOW`` lets webhooks reach although it is not public.

    networks : CIDRs whose addresses may be reached
    hosts : lower-case host names whose addresses may be reached; an entry starting with
        a dot matches every name under it
    """

    networks: tuple[IPNetwork, ...] = ()
    hosts: tuple[str, ...] = ()

    @classmethod
    def parse(cls, text: str | None) -> AllowList:
        """Parse the comma-separated setting (ValueError naming the entry that is neither)."""
        nets: list[IPNetwork] = []
        hosts: list[str] = []
        for raw in (text or "").split(","):
            entry = raw.strip().lower()
            if not entry:
                continue
            try:
                nets.append(ipaddress.ip_network(entry, strict=False))
                continue
            except ValueError:
                pass
            name = entry[1:] if entry.startswith(".") else entry
            labels = name.split(".")
            if not name or not all(
                0 < len(lab) <= 63 and lab.replace("-", "").replace("_", "").isalnum()
                for lab in labels
            ):
                raise ValueError(f"{raw.strip()!r} is neither a CIDR nor a host name")
            hosts.append(entry)
        return cls(tuple(nets), tuple(hosts))

    def allows_host(self, host: str) -> bool:
        host = host.lower().rstrip(".")
        return any(
            host == h or (h.startswith(".") and (host.endswith(h) or host == h[1:]))
            for h in self.hosts
        )

    def allows_address(self, ip: IPAddress) -> bool:
        return any(ip.version == n.version and ip in n for n in self.networks)


@dataclass(frozen=True, slots=True)
class Target:
    """A parsed webhook URL: what to connect to and what to ask for."""

    scheme: str
    host: str
    port: int
    path: str  # path and query, at least "/"

    @property
    def host_header(self) -> str:
        """The ``Host`` header: the name (IPv6 literals bracketed), the port when not default."""
        name = f"[{self.host}]" if ":" in self.host else self.host
        default = 443 if self.scheme == "https" else 80
        return name if self.port == default else f"{name}:{self.port}"


def parse_url(url: str) -> Target:
    """Split a webhook URL, refusing what is never sent (scheme, credentials, no host)."""
    if len(url) > _MAX_URL:
        raise AddressRefused(f"the URL is longer than {_MAX_URL} characters")
    try:
        parts = urlsplit(url.strip())
        port = parts.port
    except ValueError as exc:
        raise AddressRefused(f"the URL does not parse: {exc}") from None
    scheme = parts.scheme.lower()
    if scheme not in ("http", "https"):
        raise AddressRefused(f"scheme {scheme or '(none)'!r} is not allowed: use http or https")
    if parts.username is not None or parts.password is not None:
        raise AddressRefused("credentials in the URL are not allowed")
    host = (parts.hostname or "").rstrip(".")
    if not host:
        raise AddressRefused("the URL has no host")
    path = parts.path or "/"
    if parts.query:
        path += "?" + parts.query
    return Target(scheme, host, port or (443 if scheme == "https" else 80), path)


def _embedded_ipv4(ip: ipaddress.IPv6Address) -> ipaddress.IPv4Address | None:
    if ip.ipv4_mapped is not None:
        return ip.ipv4_mapped
    if ip.sixtofour is not None:
        return ip.sixtofour
    if ip in _NAT64:
        return ipaddress.IPv4Address(int(ip) & 0xFFFFFFFF)
    return None


def refusal(ip: IPAddress) -> str | None:
    """Why ``ip`` is not a public address (``"loopback"``, ``"private"``, …), or None."""
    if isinstance(ip, ipaddress.IPv6Address):
        inner = _embedded_ipv4(ip)
        if inner is not None:
            why = refusal(inner)
            return None if why is None else f"{why} (as {ip})"
    if ip.is_unspecified:
        return "unspecified"
    if ip.is_loopback:
        return "loopback"
    if ip.is_link_local:
        return "link-local"
    if ip.is_multicast:
        return "multicast"
    if isinstance(ip, ipaddress.IPv4Address) and ip in _SHARED:
        return "shared address space (100.64.0.0/10)"
    if ip.is_reserved:
        return "reserved"
    if ip.is_private:
        return "private"
    if not ip.is_global:
        return "not globally routable"
    return None


def _check(ip: IPAddress, host: str, allow: AllowList) -> str | None:
    """None when ``ip`` (reached for ``host``) may be used, else why not."""
    why = refusal(ip)
    if why is None:
        return None
    if why.startswith(("unspecified", "multicast")):
        return f"{ip} is {why}"
    if allow.allows_address(ip) or allow.allows_host(host):
        return None
    return f"{ip} is {why}; JAWQC_WEBHOOK_ALLOW does not list it"


def resolve(host: str, port: int) -> list[str]:
    """The addresses ``host`` resolves to now (system resolver), each once, in its order."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise AddressRefused(f"host {host!r} does not resolve: {exc}") from None
    out: list[str] = []
    for *_, sockaddr in infos:
        addr = str(sockaddr[0]).split("%", 1)[0]
        if addr not in out:
            out.append(addr)
    return out


def resolve_checked(
    target: Target, allow: AllowList, resolver: Resolver = resolve
) -> list[IPAddress]:
    """The addresses of ``target`` that may be reached, resolved now and each checked.

    Raises :class:`AddressRefused` with the reason when none may be (or none resolves).
    Refused addresses of a mixed answer are dropped, never tried.
    """
    try:
        literal: IPAddress | None = ipaddress.ip_address(target.host)
    except ValueError:
        literal = None
    addrs = [str(literal)] if literal is not None else resolver(target.host, target.port)
    allowed: list[IPAddress] = []
    reasons: list[str] = []
    for a in addrs:
        try:
            ip = ipaddress.ip_address(a)
        except ValueError:
            reasons.append(f"{a!r} is not an address")
            continue
        why = _check(ip, target.host, allow)
        if why is None:
            allowed.append(ip)
        else:
            reasons.append(why)
    if not allowed:
        raise AddressRefused(reasons[0] if reasons else f"host {target.host!r} has no address")
    return allowed


def check_url(url: str, allow: AllowList, resolver: Resolver = resolve) -> Target:
    """Parse ``url`` and check that its host resolves now to an address that may be reached
    (registration); each delivery attempt checks again."""
    target = parse_url(url)
    resolve_checked(target, allow, resolver)
    return target
