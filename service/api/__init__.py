"""HTTP routers, one per resource; routes only translate HTTP (no maths here)."""
