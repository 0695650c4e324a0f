"""Keyframe images: inline ones are checked, stored once under the data folder and served back;
bad ones are a 422 and leave nothing behind."""

from __future__ import annotations

import base64
import threading
from pathlib import Path
from typing import Any

import pytest

from service.settings import Settings
from tests.conftest import Api, experience
from tests.images import keyframe_name, noise_base64, png_base64, png_bytes


def _post(api: Api, *frames: dict[str, Any], n: int = 0) -> Any:
    body = experience(n, observation={"keyframes": list(frames), "camera": "wrist"})
    return api.post("/v1/spaces/lab/experiences", json=body)


def _stored_files(settings: Settings) -> list[Path]:
    root = settings.keyframe_dir
    return [p for p in root.rglob("*") if p.is_file()] if root.exists() else []


def test_an_inline_keyframe_is_stored_out_of_the_row_and_served_back(
    api: Api, app_settings: Settings
) -> None:
    api.space()
    data = png_base64(3, size=(32, 24))
    assert (
        _post(api, {"role": "before", "data": data, "media_type": "image/png"}).status_code == 201
    )
    [row] = api.get("/v1/spaces/lab/experiences").json()["items"]
    [frame] = row["observation"]["keyframes"]
    assert row["observation"]["camera"] == "wrist"
    assert "data" not in frame
    assert frame["role"] == "before"
    assert (frame["media_type"], frame["width"], frame["height"]) == ("image/png", 32, 24)
    assert frame["uri"] == f"/v1/spaces/lab/keyframes/{keyframe_name(data)}"
    served = api.get(frame["uri"])
    assert served.status_code == 200
    assert served.headers["content-type"] == "image/png"
    assert served.content == base64.b64decode(data)
    assert len(_stored_files(app_settings)) == 1


def test_the_same_image_twice_is_stored_once(api: Api, app_settings: Settings) -> None:
    api.space()
    data = png_base64(5)
    assert _post(api, {"data": data}, n=1).status_code == 201
    assert _post(api, {"data": data}, n=2).status_code == 201
    assert len(_stored_files(app_settings)) == 1


def test_jpeg_and_uri_keyframes(api: Api) -> None:
    api.space()
    jpeg = base64.b64encode(png_bytes(1, kind="JPEG")).decode()
    uri = "https://cameras.example/lab/42.png"
    assert _post(api, {"role": "after", "data": jpeg}, {"uri": uri}).status_code == 201
    frames = api.get("/v1/spaces/lab/experiences").json()["items"][0]["observation"]["keyframes"]
    assert frames[0]["media_type"] == "image/jpeg"
    assert frames[0]["uri"].endswith(".jpg")
    assert frames[1] == {"role": "frame", "uri": uri, "media_type": None}


@pytest.mark.parametrize(
    ("frame", "needle"),
    [
        ({"data": "not base64!!"}, "base64"),
        ({"data": base64.b64encode(b"plain text, not an image").decode()}, "decodable"),
        ({"data": base64.b64encode(png_bytes(1)[:40]).decode()}, "decodable"),
        ({"data": base64.b64encode(png_bytes(1, kind="GIF")).decode()}, "PNG, JPEG or WebP"),
        ({"data": base64.b64encode(png_bytes(1, kind="BMP")).decode()}, "PNG, JPEG or WebP"),
        ({"data": png_base64(1), "media_type": "image/jpeg"}, "media_type"),
        ({"data": png_base64(1), "uri": "https://x.example/a.png"}, "either"),
        ({"role": "before"}, "either"),
        ({"uri": "javascript:alert(1)"}, "uri"),
    ],
)
def test_a_bad_image_is_a_422_and_nothing_is_stored(
    api: Api, app_settings: Settings, frame: dict[str, Any], needle: str
) -> None:
    api.space()
    response = _post(api, frame)
    assert response.status_code == 422, response.text
    assert needle in response.text
    assert api.get("/v1/spaces/lab/experiences").json()["items"] == []
    assert _stored_files(app_settings) == []


def test_one_bad_image_in_a_batch_stores_nothing(api: Api, app_settings: Settings) -> None:
    api.space()
    good = experience(1, observation={"keyframes": [{"data": png_base64(1)}]})
    bad = experience(2, observation={"keyframes": [{"data": "@@@"}]})
    response = api.post("/v1/spaces/lab/experiences", json={"experiences": [good, bad]})
    assert response.status_code == 422
    assert "experiences[1].observation.keyframes[0]" in response.text
    assert api.get("/v1/spaces/lab/experiences").json()["items"] == []
    assert _stored_files(app_settings) == []


@pytest.fixture
def app_settings(migrated: Settings) -> Settings:
    return migrated.model_copy(update={"keyframe_max_bytes": 4096})


def test_an_image_over_the_size_cap_is_a_422(api: Api) -> None:
    api.space()
    noisy = noise_base64((64, 64))
    response = _post(api, {"data": noisy})
    assert response.status_code == 422
    assert "a keyframe may have 4096" in response.text


def test_keyframes_stay_in_their_space(api: Api) -> None:
    api.space()
    api.space("other")
    data = png_base64(9)
    assert _post(api, {"data": data}).status_code == 201
    name = keyframe_name(data)
    assert api.get(f"/v1/spaces/lab/keyframes/{name}").status_code == 200
    assert api.get(f"/v1/spaces/other/keyframes/{name}").status_code == 404
    assert api.get(f"/v1/spaces/lab/keyframes/{'0' * 64}.png").status_code == 404
    assert api.get("/v1/spaces/lab/keyframes/..%2F..%2Fphysmem.db").status_code in {404, 422}


@pytest.mark.parametrize("role", ["planner", "robot-elsewhere"])
def test_a_key_that_may_not_write_gets_403_before_any_image_is_opened(
    api: Api, role: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    from service.storage import keyframes

    api.space()
    api.space("other")
    opened: list[object] = []
    monkeypatch.setattr(keyframes.Image, "open", lambda *a, **k: opened.append(a))
    key = api.new_key("robot", ["other"]) if role == "robot-elsewhere" else api.new_key("planner")
    response = _post(api.as_key(key), {"data": png_base64(1)})
    assert response.status_code == 403
    assert opened == []


def test_only_png_jpeg_and_webp_decoders_see_the_bytes(
    api: Api, monkeypatch: pytest.MonkeyPatch
) -> None:
    from PIL import BmpImagePlugin, GifImagePlugin, TiffImagePlugin

    api.space()
    tried: list[str] = []
    for plugin in (
        BmpImagePlugin.BmpImageFile,
        GifImagePlugin.GifImageFile,
        TiffImagePlugin.TiffImageFile,
    ):
        real = plugin._open

        def spy(self: object, real: object = real, name: str = plugin.format) -> None:
            tried.append(name)
            real(self)  # type: ignore[operator]

        monkeypatch.setattr(plugin, "_open", spy)
    for kind in ("BMP", "GIF", "TIFF"):
        data = base64.b64encode(png_bytes(1, kind=kind)).decode()
        assert _post(api, {"data": data}).status_code == 422
    assert tried == []
    assert _post(api, {"data": png_base64(2)}).status_code == 201


def test_two_threads_saving_one_image_both_succeed(tmp_path: Path) -> None:
    from service.storage.keyframes import KeyframeStore

    store = KeyframeStore(tmp_path / "keyframes")
    failures: list[str] = []
    for round_ in range(60):
        checked = store.check({"data": noise_base64((48, 48), seed=round_)}, "frame")
        gate = threading.Barrier(4)

        def save(checked: Any = checked, gate: threading.Barrier = gate) -> None:
            gate.wait(5)
            try:
                store.save(1, checked)
            except OSError as error:
                failures.append(repr(error))

        threads = [threading.Thread(target=save) for _ in range(4)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(10)
        assert (store.root / "1" / f"{checked.sha256}.png").read_bytes() == checked.data
    assert failures == []
    assert sorted(p.name for p in (store.root / "1").iterdir() if p.name.startswith(".")) == []


def _files(settings: Settings) -> set[str]:
    return {p.name for p in _stored_files(settings)}


def test_collected_experiences_take_their_files_with_them(api: Api, app_settings: Settings) -> None:
    api.space(n_max=10, folded_ttl_episodes=1)
    images = [png_base64(n) for n in range(12)]
    shared = images[0]
    for n, data in enumerate(images):
        assert _post(api, {"data": data}, n=n).status_code == 201
    # The newest experience shows the oldest one's image again: that file must stay.
    assert _post(api, {"data": shared}, n=12).status_code == 201
    assert len(_files(app_settings)) == 12
    ended = api.post("/v1/spaces/lab/episodes/1/end", json={"success": True}).json()
    assert ended["collected"] == 3
    kept = api.get("/v1/spaces/lab/experiences").json()["items"]
    wanted = {f["uri"].rsplit("/", 1)[1] for e in kept for f in e["observation"]["keyframes"]}
    assert _files(app_settings) == wanted
    assert keyframe_name(shared) in wanted
    for name in wanted:
        assert api.get(f"/v1/spaces/lab/keyframes/{name}").status_code == 200


def test_a_deleted_space_takes_its_files_with_it(api: Api, app_settings: Settings) -> None:
    api.space()
    api.space("other")
    assert _post(api, {"data": png_base64(1)}).status_code == 201
    other = experience(1, observation={"keyframes": [{"data": png_base64(2)}]})
    assert api.post("/v1/spaces/other/experiences", json=other).status_code == 201
    assert api.delete("/v1/spaces/lab").status_code == 204
    assert _files(app_settings) == {keyframe_name(png_base64(2))}


def test_a_failed_write_leaves_no_file_behind(
    api: Api, app_settings: Settings, monkeypatch: pytest.MonkeyPatch
) -> None:
    from sqlalchemy.exc import OperationalError

    from service.operations import recording

    api.space()
    assert _post(api, {"data": png_base64(1)}, n=1).status_code == 201

    def broken(*_: object) -> None:
        raise OperationalError("INSERT", {}, Exception("disk I/O error"))

    monkeypatch.setattr(recording, "_write", broken)
    failed = _post(api, {"data": png_base64(1)}, {"data": png_base64(2)}, n=2)
    assert failed.status_code == 503
    # The image an earlier experience uses stays; the new one goes with the failed write.
    assert _files(app_settings) == {keyframe_name(png_base64(1))}
