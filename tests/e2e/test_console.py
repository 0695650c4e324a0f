"""The operator console in a real headless Chromium against a real `physmem serve` on loopback.

It uses the system's Chromium (Debian's `chromium` package) through Playwright, never a
downloaded browser, and skips when either is missing. Each test takes a screenshot of its view;
with PHYSMEM_CONSOLE_SHOTS=1 they are written to docs/console/ (the README's pictures), else
to the test's temporary folder, so a test run leaves the checkout as it found it."""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from PIL import Image

from tests.conftest import ADMIN
from tests.e2e.server import Server

sync_api = pytest.importorskip(
    "playwright.sync_api", reason="the playwright module is not installed (pip install playwright)"
)


def _chromium() -> str | None:
    named = os.environ.get("PHYSMEM_CHROMIUM")
    if named and Path(named).exists():
        return named
    if Path("/usr/bin/chromium").exists():
        return "/usr/bin/chromium"
    return shutil.which("chromium") or shutil.which("chromium-browser")


CHROMIUM = _chromium()
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="no Chromium binary (apt-get install -y chromium)"
)

DOCS_SHOTS = Path(__file__).resolve().parents[2] / "docs" / "console"
STEP_MS = 5000
SPACE = "lab"


class Seeded:
    def __init__(self, url: str, operator: str, robot: str, planner: str, rules: list[str]) -> None:
        self.url = url
        self.operator = operator
        self.robot = robot
        self.planner = planner
        self.rules = rules

    def secrets(self) -> list[str]:
        return [ADMIN, self.operator, self.robot, self.planner]

    def http(self, key: str = ADMIN) -> httpx.Client:
        return httpx.Client(
            base_url=self.url, headers={"Authorization": f"Bearer {key}"}, timeout=10
        )

    def rule(self, rule_id: str) -> tuple[dict[str, Any], str]:
        with self.http() as http:
            response = http.get(f"/v1/spaces/{SPACE}/principles/{rule_id}")
        assert response.status_code == 200, response.text
        return response.json(), response.headers["ETag"]


def _png() -> str:
    image = Image.new("RGB", (32, 32), (200, 60, 40))
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return base64.b64encode(buffer.getvalue()).decode()


def _experience(
    episode: int, step: int, blocked: bool, success: bool | None = None
) -> dict[str, Any]:
    return {
        "client_id": f"e{episode}-{step}",
        "episode": str(episode),
        "step": step,
        "action": {"type": "insert", "args": {"color": "blue"}, "text": "insert blue"},
        "outcome": {"success": not blocked if success is None else success},
        "symbolic_state": {"target_blocked_by_colors": ["green"] if blocked else []},
    }


def _seed(url: str) -> Seeded:
    with httpx.Client(
        base_url=url, headers={"Authorization": f"Bearer {ADMIN}"}, timeout=30
    ) as http:
        task = {"name": SPACE, "description": "brick insertion", "actions": ["insert", "pick"]}
        # Principles untried for 3 of the 4 episodes below are due a probe.
        space = {"name": SPACE, "task": task, "config": {"probe_after_episodes": 3}}
        assert http.post("/v1/spaces", json=space).status_code == 201
        keys = [
            http.post("/v1/keys", json={"role": role, "name": f"{role}-1"}).json()["key"]
            for role in ("operator", "robot", "planner")
        ]
        rules = []
        drafts = [
            ("AVOID", "insert", {"key": "target_blocked_by_colors", "op": "nonempty"}, "failure"),
            (
                "PREFER",
                "insert",
                {"all": [{"key": "progress", "op": "ge", "value": 0.5}]},
                "success",
            ),
            ("AVOID", "pick", {"key": "holding", "op": "eq", "value": True}, "failure"),
        ]
        for n, (kind, action, when, expect) in enumerate(drafts):
            body = {
                "type": kind,
                "statement": f"Rule {n}: {kind.lower()} {action} in this state.",
                "actions": [action],
                "when": when,
                "expect": expect,
                "confidence": 0.9 - n * 0.2,
            }
            response = http.post(f"/v1/spaces/{SPACE}/principles", json=body)
            assert response.status_code == 201, response.text
            rules.append(response.json()["id"])
        for statement, action in [
            ("Grip the peg from its side, never its top.", "grasp"),
            ("Slow approach speeds keep towers standing.", "approach"),
            ("Check the gripper is empty before a pick.", "open"),
            ("Lift pieces clear of the board when moving them.", "lift"),
        ]:
            body = {"type": "GENERAL", "statement": statement, "actions": [action]}
            response = http.post(f"/v1/spaces/{SPACE}/principles", json=body)
            assert response.status_code == 201, response.text
        yard = {"name": "yard", "task": {"name": "yard", "description": "ball navigation"}}
        assert http.post("/v1/spaces", json=yard).status_code == 201
        only = {"type": "AVOID", "statement": "Do not roll the ball uphill.", "actions": ["roll"]}
        assert http.post("/v1/spaces/yard/principles", json=only).status_code == 201
        hypothesis = {
            "type": "AVOID",
            "statement": "Picking a brick twice in a row does not help.",
            "actions": ["pick"],
            "expect": "failure",
        }
        assert http.post(f"/v1/spaces/{SPACE}/hypotheses", json=hypothesis).status_code == 201
        for episode in range(1, 5):
            batch = [_experience(episode, step, step % 2 == 0) for step in range(3)]
            if episode == 2:  # the second blocked insert is blamed on the first
                batch[2]["caused_by"] = ["e2-0"]
            if episode == 4:  # a blocked insert that went in: against the first rule
                batch.append(_experience(episode, 3, True, success=True))
                frame = {"role": "before", "data": _png(), "media_type": "image/png"}
                batch[0]["observation"] = {"keyframes": [frame]}
            response = http.post(f"/v1/spaces/{SPACE}/experiences", json={"experiences": batch})
            assert response.status_code in (200, 201), response.text
            end = http.post(
                f"/v1/spaces/{SPACE}/episodes/{episode}/end", json={"success": episode > 2}
            )
            assert end.status_code == 200, end.text
    return Seeded(url, keys[0], keys[1], keys[2], rules)


@pytest.fixture(scope="module")
def seeded(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Seeded]:
    folder = tmp_path_factory.mktemp("console")
    server = Server(
        f"sqlite:///{folder / 'console.db'}",
        folder,
        ADMIN,
        {"PHYSMEM_SCHEDULER": "false", "PHYSMEM_RATE_LIMIT_PER_SECOND": "0"},
    ).start()
    try:
        seeded = _seed(server.url)
        yield seeded
    finally:
        server.stop()
    logged = server.log_path.read_text(errors="replace")
    assert not [secret for secret in seeded.secrets() if secret in logged]


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with sync_api.sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, headless=True)
        yield launched
        launched.close()


@pytest.fixture
def page(browser: Any, seeded: Seeded) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1280, "height": 800}, accept_downloads=True)
    opened = context.new_page()
    opened.set_default_timeout(STEP_MS)
    urls: list[str] = []
    errors: list[str] = []
    opened.on("request", lambda request: urls.append(request.url))
    opened.on("pageerror", lambda error: errors.append(str(error)))
    yield opened
    context.close()
    # The key travels in a header only, never in an address.
    assert not [u for u in urls if any(secret in u for secret in seeded.secrets())]
    assert not errors


def _sign_in(page: Any, seeded: Seeded, key: str) -> None:
    page.goto(seeded.url + "/console")
    page.get_by_label("API key").fill(key)
    page.get_by_role("button", name="Sign in").click()


_SHOTS: dict[str, Path] = {}


@pytest.fixture(scope="module", autouse=True)
def _shots_folder(tmp_path_factory: pytest.TempPathFactory) -> None:
    if os.environ.get("PHYSMEM_CONSOLE_SHOTS") == "1":
        _SHOTS["folder"] = DOCS_SHOTS
    else:
        _SHOTS["folder"] = tmp_path_factory.mktemp("console-shots")


def _shot(page: Any, name: str) -> None:
    folder = _SHOTS["folder"]
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.png"
    page.screenshot(path=str(path))
    assert path.stat().st_size > 0


def _row(page: Any, rule_id: str) -> Any:
    return page.locator(f'tr[data-rule="{rule_id}"]')


def test_a_robot_key_is_refused(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, "not-a-key")
    sync_api.expect(page.locator("#signin-error")).to_contain_text("not recognised")
    _sign_in(page, seeded, seeded.robot)
    sync_api.expect(page.locator("#signin-error")).to_contain_text("Refused")
    sync_api.expect(page.locator("#app")).to_be_hidden()
    assert page.evaluate("sessionStorage.getItem('physmem.key')") is None
    _shot(page, "signin-refused")
    _sign_in(page, seeded, seeded.planner)
    sync_api.expect(page.locator("#signin-error")).to_contain_text("Refused")


def test_list_edit_and_resolve_a_conflict(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, seeded.operator)
    sync_api.expect(page.locator("#whoami")).to_have_text("signed in as operator")
    assert page.evaluate("sessionStorage.getItem('physmem.key')") == seeded.operator
    for rule_id in seeded.rules:
        sync_api.expect(_row(page, rule_id)).to_be_visible()
    first = _row(page, seeded.rules[0])
    sync_api.expect(first).to_contain_text("insert when target_blocked_by_colors is not empty")
    sync_api.expect(first).to_contain_text("90%")
    _shot(page, "principles")

    # A plain edit.
    first.get_by_role("button", name="Edit").click()
    page.get_by_label("Statement").fill("Never insert into a blocked slot.")
    page.get_by_label("Importance (0 to 1)").fill("0.7")
    page.get_by_role("button", name="Save", exact=True).click()
    sync_api.expect(first).to_contain_text("Never insert into a blocked slot.")
    rule, _ = seeded.rule(seeded.rules[0])
    assert (rule["statement"], rule["importance"]) == ("Never insert into a blocked slot.", 0.7)

    # Someone else edits behind the page's back; the page's save is refused, then overwrites.
    first.get_by_role("button", name="Edit").click()
    page.get_by_label("Statement").fill("Mine: clear the slot first.")
    _, etag = seeded.rule(seeded.rules[0])
    with seeded.http(seeded.operator) as http:
        theirs = http.patch(
            f"/v1/spaces/{SPACE}/principles/{seeded.rules[0]}",
            json={"statement": "Theirs: wait for the slot."},
            headers={"If-Match": etag},
        )
    assert theirs.status_code == 200, theirs.text
    page.get_by_role("button", name="Save", exact=True).click()
    detail = page.locator("#rule-detail")
    sync_api.expect(detail).to_contain_text("412")
    sync_api.expect(detail.locator("td.theirs").first).to_have_text("Theirs: wait for the slot.")
    sync_api.expect(detail.locator("td.mine").first).to_have_text("Mine: clear the slot first.")
    _shot(page, "conflict")
    page.get_by_role("button", name="Overwrite with mine").click()
    sync_api.expect(first).to_contain_text("Mine: clear the slot first.")
    assert seeded.rule(seeded.rules[0])[0]["statement"] == "Mine: clear the slot first."

    # And once more, keeping theirs.
    first.get_by_role("button", name="Edit").click()
    page.get_by_label("Statement").fill("Mine again.")
    _, etag = seeded.rule(seeded.rules[0])
    with seeded.http(seeded.operator) as http:
        http.patch(
            f"/v1/spaces/{SPACE}/principles/{seeded.rules[0]}",
            json={"statement": "Theirs again."},
            headers={"If-Match": etag},
        )
    page.get_by_role("button", name="Save", exact=True).click()
    page.get_by_role("button", name="Take theirs").click()
    sync_api.expect(first).to_contain_text("Theirs again.")
    assert seeded.rule(seeded.rules[0])[0]["statement"] == "Theirs again."


def test_pin_retire_restore_and_history(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, seeded.operator)
    row = _row(page, seeded.rules[1])
    row.get_by_role("button", name="Pin").click()
    sync_api.expect(row).to_contain_text("active, pinned")
    # What was done stays in the status line beside the page count.
    sync_api.expect(page.locator("#status")).to_contain_text(f"Saved {seeded.rules[1]}")
    sync_api.expect(page.locator("#status")).to_contain_text("on page 1")
    assert seeded.rule(seeded.rules[1])[0]["pinned"] is True
    row.get_by_role("button", name="Retire").click()
    sync_api.expect(row.get_by_role("button", name="Restore")).to_be_visible()
    assert seeded.rule(seeded.rules[1])[0]["status"] == "retired"
    row.get_by_role("button", name="Restore").click()
    sync_api.expect(row.get_by_role("button", name="Retire")).to_be_visible()
    assert seeded.rule(seeded.rules[1])[0]["status"] == "active"

    page.locator("#p-status").select_option("active")
    page.get_by_role("button", name="Apply").click()
    sync_api.expect(row).to_be_visible()

    row.get_by_role("button", name="History").click()
    history = page.locator("#rule-detail ol.history")
    sync_api.expect(history.locator("li.change")).to_have_count(4)
    sync_api.expect(history).to_contain_text("status: ")
    sync_api.expect(history.locator("ins", has_text="retired").first).to_be_visible()
    sync_api.expect(history).to_contain_text(" by ")
    _shot(page, "history")

    delete = _row(page, seeded.rules[2]).get_by_role("button", name="Delete")
    delete.click()
    page.get_by_role("button", name="Confirm delete").click()
    sync_api.expect(_row(page, seeded.rules[2])).to_have_count(0)
    sync_api.expect(page.locator("#status")).to_contain_text(f"Deleted {seeded.rules[2]}")
    with seeded.http() as http:
        gone = http.get(f"/v1/spaces/{SPACE}/principles/{seeded.rules[2]}")
    assert gone.status_code == 404


def test_import_and_export(page: Any, seeded: Seeded, tmp_path: Path) -> None:
    prior = tmp_path / "prior.json"
    statement = "Imported: reorient a lying brick before inserting it."
    prior.write_text(
        json.dumps(
            {
                "principles": [
                    {
                        "type": "PREFER",
                        "statement": statement,
                        "actions": ["reorient"],
                        "expect": "success",
                    }
                ],
                "hypotheses": [],
            }
        )
    )
    _sign_in(page, seeded, seeded.operator)
    page.get_by_role("tab", name="Import / export").click()
    page.get_by_label("Import a file").set_input_files(str(prior))
    page.get_by_role("button", name="Import", exact=True).click()
    result = page.locator("#transfer-result")
    sync_api.expect(result).to_contain_text("Imported 1 principle(s)")
    _shot(page, "import")
    with seeded.http() as http:
        listed = http.get(f"/v1/spaces/{SPACE}/principles", params={"limit": 500}).json()
    assert statement in [r["statement"] for r in listed["items"]]

    with page.expect_download() as download:
        page.get_by_role("button", name="Export this space").click()
    exported = json.loads(Path(download.value.path()).read_text())
    assert statement in [r["statement"] for r in exported["principles"]]

    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"principles": [{"type": "NOPE", "statement": "x"}]}))
    page.get_by_label("Import a file").set_input_files(str(bad))
    page.get_by_role("button", name="Import", exact=True).click()
    sync_api.expect(result).to_contain_text("Import refused: ")


def test_a_bad_config_value_shows_its_422(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, seeded.operator)
    page.get_by_role("tab", name="Config").click()
    n_max = page.get_by_label("n max", exact=True)
    sync_api.expect(n_max).to_have_value("3000")
    n_max.fill("1")
    page.get_by_role("button", name="Save config").click()
    sync_api.expect(page.locator("#config-error")).to_contain_text("n_max")
    sync_api.expect(page.locator("#cfg-n_max-error")).to_contain_text("10")
    _shot(page, "config-422")
    with seeded.http() as http:
        assert http.get(f"/v1/spaces/{SPACE}").json()["config"]["n_max"] == 3000

    sync_api.expect(page.get_by_label("embedder", exact=True)).to_have_value("hashing")
    n_max.fill("2500")
    page.get_by_role("button", name="Save config").click()
    sync_api.expect(page.locator("#status")).to_contain_text("Config saved: n_max")
    with seeded.http() as http:
        assert http.get(f"/v1/spaces/{SPACE}").json()["config"]["n_max"] == 2500


def test_hypotheses_episodes_curves_and_keys(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, ADMIN)
    sync_api.expect(page.locator("#whoami")).to_have_text("signed in as admin")
    # Keyboard: the tabs are reachable and the arrow keys move between them.
    page.get_by_role("tab", name="Principles").focus()
    page.keyboard.press("ArrowRight")
    sync_api.expect(page.get_by_role("tab", name="Hypotheses")).to_be_focused()
    hypotheses = page.locator("#hypotheses-list")
    sync_api.expect(hypotheses).to_contain_text("Picking a brick twice in a row does not help.")
    with seeded.http() as http:
        listed = http.get(f"/v1/spaces/{SPACE}/principles", params={"status": "active"}).json()
    due = [rule["statement"] for rule in listed["items"] if rule["probe_due"]]
    assert due  # principles that predict an outcome, untried for 4 episodes (unless pinned)
    probes = page.locator("#probes-list tbody tr")
    sync_api.expect(probes).to_have_count(len(due))
    for statement in due:
        sync_api.expect(page.locator("#probes-list")).to_contain_text(statement)
    sync_api.expect(probes.first).to_contain_text("not tried for 4 episodes")
    _shot(page, "hypotheses")

    page.get_by_role("tab", name="Episodes").click()
    episodes = page.locator("#episodes-list")
    sync_api.expect(episodes).to_contain_text("Episode 4")
    sync_api.expect(episodes.locator("td.bad").first).to_be_visible()
    _shot(page, "episodes")

    page.get_by_role("tab", name="Curves").click()
    sync_api.expect(page.locator("#curves svg polyline")).to_have_count(2)
    sync_api.expect(page.locator("#curves")).to_contain_text("over 4 episodes")
    _shot(page, "curves")

    page.get_by_role("tab", name="Keys").click()
    keys = page.locator("#keys-list")
    sync_api.expect(keys).to_contain_text("operator-1")
    sync_api.expect(keys).to_contain_text("robot-1")
    assert seeded.operator not in keys.inner_text()
    _shot(page, "keys")


def test_principles_are_filtered_and_paged_by_the_service(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, seeded.operator)
    rows = page.locator("#principles-list tbody tr")
    page.get_by_label("Action type").fill("grasp")
    page.get_by_role("button", name="Apply").click()
    sync_api.expect(rows).to_have_count(1)
    sync_api.expect(rows).to_contain_text("Grip the peg")

    page.get_by_label("Action type").fill("")
    page.get_by_label("Per page").select_option("5")
    page.get_by_role("button", name="Apply").click()
    sync_api.expect(rows).to_have_count(5)
    sync_api.expect(page.get_by_role("button", name="Previous page")).to_be_disabled()
    first_page = {rows.nth(i).get_attribute("data-rule") for i in range(5)}
    page.get_by_role("button", name="Next page").click()
    sync_api.expect(page.locator("#status")).to_contain_text("on page 2")
    second_page = {rows.nth(i).get_attribute("data-rule") for i in range(rows.count())}
    assert second_page
    assert not first_page & second_page
    page.get_by_role("button", name="Previous page").click()
    sync_api.expect(page.locator("#status")).to_contain_text("on page 1")
    assert {rows.nth(i).get_attribute("data-rule") for i in range(5)} == first_page

    # The service sorts across pages: page 2 goes on where page 1 stopped.
    page.get_by_label("Sort by").select_option("contradict")
    page.get_by_label("Sort by").select_option("confidence")
    # The status reads "Loading" until the answer to the last sort is on screen.
    sync_api.expect(page.locator("#status")).to_contain_text("on page 1")
    bars = page.locator("#principles-list .bar-wrap .num")
    sync_api.expect(bars).to_have_count(5)
    shown = [float(t.rstrip("%")) for t in bars.all_inner_texts()]
    page.get_by_role("button", name="Next page").click()
    sync_api.expect(page.locator("#status")).to_contain_text("on page 2")
    shown += [float(t.rstrip("%")) for t in bars.all_inner_texts()]
    # Every principle the space holds now (the other tests of the module may have deleted
    # some, in whatever order the workers ran them), across the two pages.
    with seeded.http() as http:
        listed = http.get(f"/v1/spaces/{SPACE}/principles", params={"limit": 500}).json()
    assert len(shown) == len(listed["items"]) > 5
    assert shown == sorted(shown, reverse=True)
    # Importance sorts the page on screen (it decays with the clock, the service cannot).
    page.get_by_label("Sort by").select_option("importance")
    sync_api.expect(page.locator("#status")).to_contain_text("on page 2")


def test_spaces_session_and_labels(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, seeded.operator)
    rows = page.locator("#principles-list tbody tr")
    sync_api.expect(page.locator("#status")).to_contain_text("on page 1")
    page.get_by_label("Space", exact=True).select_option("yard")
    sync_api.expect(rows).to_have_count(1)
    sync_api.expect(rows).to_contain_text("Do not roll the ball uphill.")

    # A reload keeps the tab signed in and on its space; signing out forgets the key.
    page.reload()
    sync_api.expect(page.locator("#whoami")).to_have_text("signed in as operator")
    sync_api.expect(page.get_by_label("Space", exact=True)).to_have_value("yard")
    sync_api.expect(rows).to_have_count(1)

    # Every control has a label, and focus is visible.
    for view in ["Principles", "Episodes", "Config", "Import / export"]:
        page.get_by_role("tab", name=view).click()
        unlabelled = page.evaluate(
            """() => [...document.querySelectorAll('input, select, textarea')]
                .filter((c) => c.offsetParent !== null && c.labels.length === 0)
                .map((c) => c.id || c.name)"""
        )
        assert unlabelled == [], (view, unlabelled)
    page.keyboard.press("Tab")
    outline = page.evaluate("getComputedStyle(document.activeElement).outlineStyle")
    assert outline == "solid"

    page.get_by_role("button", name="Sign out").click()
    sync_api.expect(page.get_by_label("API key")).to_be_visible()
    assert page.evaluate("sessionStorage.getItem('physmem.key')") is None


def test_evidence_of_a_rule_with_its_keyframes(page: Any, seeded: Seeded) -> None:
    _sign_in(page, seeded, seeded.operator)
    _row(page, seeded.rules[0]).get_by_role("button", name="Evidence").click()
    evidence = page.locator("#rule-detail")
    sync_api.expect(evidence).to_contain_text("9 of 13 experience(s) read match")
    sync_api.expect(evidence).to_contain_text("8 support, 1 contradict")
    sync_api.expect(evidence.locator("td.against")).to_have_count(1)
    # The consequence links the robot reported, both ways.
    blamed = evidence.locator('tr:has(td.links:text("blamed on episode 2 step 0"))')
    sync_api.expect(blamed).to_have_count(1)
    sync_api.expect(blamed).to_contain_text("failure")
    sync_api.expect(evidence.locator('td.links:text("led to episode 2 step 2")')).to_have_count(1)
    thumb = evidence.locator("img.thumb")
    sync_api.expect(thumb).to_have_count(1)
    page.wait_for_function(
        "() => document.querySelector('img.thumb').naturalWidth === 32", timeout=STEP_MS
    )
    thumb.scroll_into_view_if_needed()
    _shot(page, "evidence")

    page.get_by_role("tab", name="Hypotheses").click()
    page.locator("#hypotheses-list").get_by_role("button", name="Evidence").click()
    sync_api.expect(page.locator("#hypothesis-detail")).to_contain_text("No stored experience")


def test_the_page_evaluates_rules_as_the_service_does(page: Any, seeded: Seeded) -> None:
    vectors = json.loads((Path(__file__).parents[1] / "data" / "predicates.json").read_text())
    page.goto(seeded.url + "/console/")
    wrong = page.evaluate(
        """async (vectors) => {
            const { holds } = await import("./predicate.js");
            return vectors.valid
                .filter((c) => holds(c.when, vectors.state) !== c.expect)
                .map((c) => c.name);
        }""",
        vectors,
    )
    assert wrong == []


def test_ten_thousand_principles_are_read_a_page_at_a_time(page: Any, seeded: Seeded) -> None:
    words = ["red", "blue", "green", "tall", "short", "wide", "narrow", "heavy", "light", "round"]
    with seeded.http() as http:
        http.timeout = httpx.Timeout(60)
        space = {"name": "zbig", "task": {"name": "zbig"}}
        assert http.post("/v1/spaces", json=space).status_code == 201
        for start in range(0, 10_000, 2_000):
            principles = [
                {
                    "type": "AVOID",
                    "statement": f"Avoid a{i} when f{i} reads "
                    f"{words[i % 10]} {words[i // 10 % 10]} {words[i // 100 % 10]}.",
                    "actions": [f"a{i}"],
                    "when": {"key": f"f{i}", "op": "exists"},
                    "expect": "failure",
                }
                for i in range(start, start + 2_000)
            ]
            imported = http.post(
                "/v1/spaces/zbig/import", json={"principles": principles, "hypotheses": []}
            )
            assert imported.json()["principles"] == 2_000, imported.text
    requests: list[str] = []
    page.on("request", lambda request: requests.append(request.url))
    _sign_in(page, seeded, seeded.operator)
    page.get_by_label("Space", exact=True).select_option("zbig")
    rows = page.locator("#principles-list tbody tr")
    sync_api.expect(rows).to_have_count(25)
    page.get_by_role("button", name="Next page").click()
    sync_api.expect(page.locator("#status")).to_contain_text("on page 2")
    sync_api.expect(rows).to_have_count(25)
    page.get_by_label("Action type").fill("a9876")
    page.get_by_role("button", name="Apply").click()
    sync_api.expect(rows).to_have_count(1)
    sync_api.expect(rows).to_contain_text("Avoid a9876")
    listed = [u for u in requests if "/v1/spaces/zbig/principles" in u]
    assert listed
    assert all("limit=25" in u for u in listed)
