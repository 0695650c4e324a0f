"""The console's files: served without a key, self-contained, and outside the API's schema."""

from __future__ import annotations

import re

import pytest

from tests.conftest import Api


def test_console_redirects_to_its_folder(api: Api) -> None:
    response = api.as_key(None).get("/console", follow_redirects=False)
    assert response.status_code == 308
    assert response.headers["location"] == "console/"


def test_console_page_needs_no_key_and_loads_only_its_own_files(api: Api) -> None:
    response = api.as_key(None).get("/console/")
    assert response.status_code == 200
    assert response.headers["content-type"].startswith("text/html")
    assert "default-src 'self'" in response.headers["content-security-policy"]
    assert not re.search(r"https?://", response.text)
    references = re.findall(r"""(?:src|href)=["']([^"'#]+)["']""", response.text)
    assert set(references) == {"console.css", "console.js"}
    for reference in references:
        asset = api.as_key(None).get(f"/console/{reference}")
        assert asset.status_code == 200, reference
        assert not re.search(r"https?://(?!www\.w3\.org/2000/svg)", asset.text), reference


@pytest.mark.parametrize("name", ["missing.js", "..%2Fapp.py", "__init__.py"])
def test_other_names_are_404_with_a_detail(api: Api, name: str) -> None:
    response = api.as_key(None).get(f"/console/{name}")
    assert response.status_code == 404
    assert "detail" in response.json()


def test_console_is_not_in_the_schema(api: Api) -> None:
    spec = api.as_key(None).get("/openapi.json").json()
    assert not [path for path in spec["paths"] if path.startswith("/console")]


def test_the_key_is_kept_in_session_storage_and_sent_as_a_header(api: Api) -> None:
    script = api.as_key(None).get("/console/console.js").text
    assert "sessionStorage" in script
    assert "localStorage" not in script
    assert "Authorization: `Bearer" in script
