"""A returned path's certificate, cached in the path, and its summary in ``meta``."""

from __future__ import annotations

from typing import Any

import numpy as np

from .path import Path


def _cert_summary(cert: Any) -> dict[str, Any]:
    return {
        "ok": bool(cert.ok),
        "normal": bool(cert.normal),
        "unique": bool(cert.unique),
        "k": [float(v) for v in np.asarray(cert.k)],
        "c": float(cert.c),
        "H": float(cert.H),
        "margin": float(cert.margin),
        "residual": float(np.abs(cert.residuals).max(initial=0.0)),
        "reason": str(cert.reason),
    }


def _finish(path: Path, tol: float) -> Path:
    """Attach the certificate (cached in the path) and its summary (in ``meta``)."""
    cert = path.certificate(tol)
    path._meta["certificate"] = _cert_summary(cert)
    return path
