"""The browsable surface: /docs and /redoc work offline, and / says where to go."""

from __future__ import annotations

import re

import pytest

from tests.conftest import Api

_REFERENCES = re.compile(
    r"""(?:src|href)=["']([^"']+)["']|(?:url|openapi_url)\s*:\s*['"]([^'"]+)['"]"""
)


def _references(html: str) -> list[str]:
    return [a or b for a, b in _REFERENCES.findall(html)]


@pytest.mark.parametrize("page", ["/docs", "/redoc"])
def test_api_docs_load_nothing_from_another_host(api: Api, page: str) -> None:
    response = api.as_key(None).get(page)
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/html")
    assert not re.search(r"https?://", response.text), re.findall(r"https?://\S+", response.text)
    references = _references(response.text)
    assert any(r.endswith(".js") for r in references), references
    for reference in references:
        assert api.as_key(None).get(reference).status_code == 200, reference


def test_docs_offer_bearer_authorization(api: Api) -> None:
    spec = api.as_key(None).get("/openapi.json").json()
    assert spec["components"]["securitySchemes"]["HTTPBearer"]["scheme"] == "bearer"
    assert {"HTTPBearer": []} in spec["paths"]["/v1/spaces"]["get"]["security"]


def test_landing_page_links_docs_health_and_console(api: Api) -> None:
    response = api.as_key(None).get("/")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/html")
    links = set(re.findall(r'href="([^"]+)"', response.text))
    assert links == {"docs", "healthz", "readyz", "console"}
    for link in ("docs", "healthz", "readyz"):
        assert api.as_key(None).get("/" + link).status_code == 200, link
