"""Signed webhooks for MES push (Standard Webhooks; DESIGN.md §6, issue 14).

An event (an inspection reaching ``completed`` or ``rejected``, later a finished batch)
writes one delivery row per subscribed endpoint in the transaction of the event itself
(:func:`service.webhooks.events.enqueue_event`). A sender in each server process
(:class:`service.webhooks.delivery.WebhookSender`, started and stopped with the app) claims
due rows with a lease, signs the stored body (:mod:`service.webhooks.signing`), sends it to
an address it has just resolved and checked (:mod:`service.webhooks.ssrf`) and records the
attempt; failures are retried with exponential back-off and jitter over a horizon. The
endpoints themselves are registered, changed and removed by :mod:`service.webhooks.manage`.

Modules: ``events`` (the event-type registry, payloads, enqueueing), ``signing``, ``ssrf``,
``delivery`` (one HTTP attempt, back-off, the sender), ``manage`` (the admin use cases).
"""

__all__: list[str] = []
