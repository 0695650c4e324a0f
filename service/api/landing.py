"""The page at ``/``: where a person who opened the service's address in a browser goes next."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import HTMLResponse

from service import __version__

router = APIRouter(include_in_schema=False)

_PAGE = f"""<!doctype html>
<html lang="en">
<head><meta charset="utf-8"><title>PhysMem</title></head>
<body>
<h1>PhysMem {__version__}</h1>
<p>A memory service for robot planners: experiences in, verified principles out.</p>
<ul>
<li><a href="docs">/docs</a>: the API, to read and try (Authorize with an API key)</li>
<li><a href="healthz">/healthz</a>: liveness</li>
<li><a href="readyz">/readyz</a>: readiness (database reachable, schema at head)</li>
<li><a href="console">/console</a>: the operator console (paste an operator key)</li>
</ul>
</body>
</html>
"""


@router.get("/")
async def landing() -> HTMLResponse:
    return HTMLResponse(_PAGE)
