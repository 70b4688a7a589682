"""report.html as a reader meets it: self-contained (images embedded), the status and the
reading first, tables without Python reprs, the μ-bound sentence when (and only when) the bound
is exceeded, any status rendered (on the synthetic record of test_walk_report, no simulation).
"""

from __future__ import annotations

import base64
import copy
import dataclasses
import json
import re
from html import escape
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sagittal.analysis import walk_report
from sagittal.sim.walk_setup import walk_metrics
from tests.analysis.test_human_likeness import SHIFT, winter_walk
from tests.analysis.test_walk_report import RECORD, truncated

#: The synthetic record with the metrics a real walk has (RMS errors, trunk range, heel strikes).
WALKED = dataclasses.replace(RECORD, metrics=walk_metrics(RECORD, 1.25))
MU_SENTENCE = "the desired gait's own rates exceed μ, so the bound as printed does not hold for this gait"


class _Text(HTMLParser):
    """The page's visible text and every attribute value."""

    def __init__(self) -> None:
        super().__init__()
        self.text: list[str] = []
        self.attrs: list[tuple[str, str, str]] = []
        self._skip = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self._skip += tag in ("style", "script")
        self.attrs += [(tag, k, v or "") for k, v in attrs]

    def handle_endtag(self, tag: str) -> None:
        self._skip -= tag in ("style", "script")

    def handle_data(self, data: str) -> None:
        if not self._skip:
            self.text.append(data)


def _parse(page: str) -> _Text:
    parser = _Text()
    parser.feed(page)
    return parser


def _visible(page: str) -> str:
    return " ".join(_parse(page).text)


def _page(record: Any = WALKED, edit: Any = None) -> str:
    """report_html of ``record`` without images; ``edit(summary)`` may change the summary first."""
    s = walk_report.summary(record)
    if edit is not None:
        edit(s)
    return walk_report.report_html(record, s)


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return walk_report.write_run_folder(WALKED, tmp_path_factory.mktemp("html") / "run", "cycles = 2.5\n",
                                        gif_max_frames=4)


def test_images_are_embedded_and_nothing_is_external(folder: Path) -> None:
    page = (folder / "report.html").read_text(encoding="utf-8")
    parsed = _parse(page)
    sources = [v for tag, k, v in parsed.attrs if k == "src"]
    assert len(sources) == len(walk_report.FIGURES) + 1  # every figure and the GIF
    assert all(v.startswith(("data:image/png;base64,", "data:image/gif;base64,")) for v in sources)
    assert not re.search(r"""src=["'](?!data:)""", page)
    # the embedded bytes are the files beside the page
    embedded = {base64.b64decode(v.split(",", 1)[1]) for v in sources}
    for name in [f for f, _, _ in walk_report.FIGURES] + [walk_report.GIF_NAME]:
        assert (folder / name).read_bytes() in embedded, name
    # no URL leaves the folder: links only to the run's own files, no remote or absolute address
    hrefs = [v for _, k, v in parsed.attrs if k == "href"]
    assert hrefs and all((folder / h).is_file() and "/" not in h for h in hrefs)
    stripped = re.sub(r"data:[a-z/]+;base64,[A-Za-z0-9+/=]+", "", page)
    assert not re.search(r"https?:|//[a-z]|url\(|@import", stripped)


def test_still_self_contained_when_a_figure_is_missing(tmp_path: Path) -> None:
    page = walk_report.report_html(WALKED, walk_report.summary(WALKED), folder=tmp_path)  # empty folder
    assert "src=" not in page
    assert "fig16_ankle_tracking.png was not written" in _visible(page)


#: What a Python repr leaves in text: None/True/False/nan, dict braces, quoted keys or names, a
#: bracketed list of numbers, numpy's names.
REPR = re.compile(r"\bNone\b|\bTrue\b|\bFalse\b|\bnan\b|\{'|(?<!\w)'\w+'|\[\s*-?\d+(\.\d+)?(e-?\d+)?\s*,|"
                  r"np\.float|array\(")


def _with_open_decay(s: dict[str, Any]) -> None:
    s["metrics"]["heel_strike_errors"][0]["decay_s"] = None  # a strike that does not settle


def test_no_python_reprs() -> None:
    page = _page(edit=_with_open_decay)
    text = _visible(page)
    assert not REPR.search(text), REPR.search(text)
    assert "decay_s" not in page
    assert "does not settle" in text
    # the check itself catches what the old page showed
    assert REPR.search("decay s: {'time_s': 0.5, 'decay_s': None}")
    assert REPR.search("range [-0.0291, 0.115]")
    assert REPR.search("phases ['flight', 'double_support']")
    assert not REPR.search("the desired gait's own rates, the run's status")


def test_tables_are_grouped_with_units() -> None:
    page = _page()
    captions = re.findall(r"<h3>([^<]+)</h3>", page)
    for wanted in ("Tracking error from cycle 2 on [deg]", "Heel strikes", "Unilateral-contact checks",
                   "Zero-moment point", "Frozen-time bound of eq. 28", "Events", "Timing"):
        assert any(c.startswith(wanted) for c in captions), wanted
    tracking = page[page.index("Tracking error from cycle 2"):]
    tracking = tracking[:tracking.index("</table>")]
    rms = WALKED.metrics["rms_error_deg_from_cycle_2"]
    for joint in ("hip", "knee", "ankle"):  # joint rows, side columns
        row = re.search(rf"<tr><th>{joint}</th><td>([^<]+)</td><td>([^<]+)</td>", tracking)
        assert row is not None, joint
        assert float(row.group(1)) == pytest.approx(rms[f"right_{joint}"], abs=5e-4)
        assert float(row.group(2)) == pytest.approx(rms[f"left_{joint}"], abs=5e-4)
    strikes = page[page.index("<h3>Heel strikes"):]
    strikes = strikes[strikes.index("<tbody>"):strikes.index("</table>")]
    assert strikes.count("<tr><th>") == len(WALKED.metrics["heel_strike_errors"])


def test_status_and_reading_come_first(folder: Path) -> None:
    page = (folder / "report.html").read_text(encoding="utf-8")
    body = page[page.index("<body>"):]
    banner = body.index('class="status')
    reading = body.index('class="reading"')
    first_figure = body.index("<figure>")
    first_table = body.index("<table>")
    assert banner < reading < first_figure < first_table
    assert "COMPLETED" in body[banner:reading]
    # the figures a reader came for (Figs. 16-19, the GIF) before the tables, the rest after
    before = body[:first_table]
    after = body[first_table:]
    for name in (*walk_report.KEY_FIGURES, walk_report.GIF_NAME):
        assert f"({name})" in before and f"({name})" not in after, name
    for name in {f for f, _, _ in walk_report.FIGURES} - set(walk_report.KEY_FIGURES):
        assert f"({name})" in after and f"({name})" not in before, name


def test_reading_states_the_key_numbers() -> None:
    s = walk_report.summary(WALKED)
    text = " ".join(t for t, _ in walk_report.reading(s))
    rms = WALKED.metrics["rms_error_deg_from_cycle_2"]
    assert f"{rms['right_knee']:.2f}/{rms['left_knee']:.2f}° at the knees" in text
    lo, hi = WALKED.metrics["trunk_deg_range_from_cycle_2"]
    assert f"between {lo:.2f}° and {hi:.2f}°" in text
    assert f"{100 * s['zmp']['inside_fraction']:.1f} %" in text
    assert f"On {s['contact_violations']['any']['total']} samples" in text  # the flagged samples
    assert "scheduled controller walked" in text


def test_mu_sentence_when_the_bound_is_exceeded() -> None:
    s = walk_report.summary(WALKED)
    fraction = s["mu_bound"]["violation_fraction"]
    assert 0.0 < fraction < 1.0
    page = _page()
    text = _visible(page)
    assert MU_SENTENCE in text
    assert f"exceeded on {100 * fraction:.1f} % of samples" in text
    # it is read beside the status, not only in the tables: in the reading paragraph, highlighted
    reading = page[page.index('class="reading"'):page.index("</p>", page.index('class="reading"'))]
    assert MU_SENTENCE.replace("'", "&#x27;") in reading and 'class="caveat"' in reading


def test_no_mu_sentence_when_the_bound_holds() -> None:
    calm = dataclasses.replace(WALKED, mu_rad_s=float(np.max(WALKED.rate_norm_rad_s)) + 1.0)
    s = walk_report.summary(calm)
    assert s["mu_bound"]["violation_samples"] == 0
    text = _visible(_page(calm))
    assert MU_SENTENCE not in text and "is exceeded" not in text
    assert "stay within the eq. 28 frozen-time bound" in text


def test_no_contact_caveat_when_the_feet_hold() -> None:
    clean = dataclasses.replace(WALKED, flags=np.zeros_like(WALKED.flags))
    text = _visible(_page(clean))
    assert "No sample broke the unilateral-contact conditions" in text
    assert "a real foot cannot" not in text


@pytest.mark.parametrize("status", ["COMPLETED", "FALLEN", "FAILED", "CONTACT_VIOLATED", "<odd & new>"])
def test_every_status_renders_with_its_reason(status: str) -> None:
    reason = "" if status == "COMPLETED" else "left foot slipped at t = 0.41 s"
    record = dataclasses.replace(WALKED, status=status, reason=reason)

    def extra(s: dict[str, Any]) -> None:  # a key the report does not know (e.g. a new check)
        s["first_violation"] = {"time_s": 0.41, "foot": "left", "kind": "slips", "sample": 41}

    page = _page(record, extra)
    body = page[page.index("<body>"):]
    banner = body[body.index('class="status'):body.index("</div>")]
    assert banner.count("<") == 0 or "&lt;" in banner  # escaped, no markup injected
    known = {"COMPLETED": "status-completed", "FALLEN": "status-fallen", "FAILED": "status-failed"}
    assert known.get(status, "status-other") in banner
    assert "status-other" in walk_report._CSS  # the neutral/warning style exists
    assert escape(status) in banner and escape(reason) in banner
    assert body.index('class="status') < body.index("<table>")
    text = _visible(page)
    assert not REPR.search(text)
    assert "first violation: time s 0.410" in text and "foot left" in text  # the new key, as a table row
    if status not in known:
        assert f"The run ended {status}: {reason}." in text


def test_fallen_banner_says_when() -> None:
    fallen = dataclasses.replace(truncated(WALKED, 70), metrics=walk_metrics(truncated(WALKED, 70), 0.5))
    line = walk_report.status_line(walk_report.summary(fallen))
    assert line == "FALLEN: trunk left the envelope (at t = 0.690 s)"
    text = " ".join(t for t, _ in walk_report.reading(walk_report.summary(fallen)))
    assert "The robot fell at t = 0.690 s: trunk left the envelope." in text


def test_summary_json_is_unchanged_by_the_page(folder: Path) -> None:
    s = json.loads((folder / "summary.json").read_text())
    again = copy.deepcopy(s)
    walk_report.report_html(WALKED, s)
    assert s == again  # the page reads the summary, never edits it


def test_fall_time_is_said_once() -> None:
    reason = "fell at t = 0.690 s: trunk 30.0° (limit ±30°)"  # the walk's own wording
    cut = truncated(WALKED, 70, reason=reason)
    fallen = dataclasses.replace(cut, metrics=walk_metrics(cut, 0.5))
    s = walk_report.summary(fallen)
    assert walk_report.status_line(s) == f"FALLEN: {reason}"
    text = " ".join(t for t, _ in walk_report.reading(s))
    assert "The robot fell at t = 0.690 s: trunk 30.0° (limit ±30°)." in text
    assert text.count("0.690") == 1


def test_human_likeness_table_shows_the_comparison() -> None:
    walk = winter_walk((0.5, 1.49, 2.45), 1.2)  # Winter's stride + SHIFT, one stride in cycle 3
    s = walk_report.summary(walk)
    assert s["human_likeness"]["strides"] == 1 and s["human_likeness"]["cycles"] == [3]
    page = walk_report.report_html(walk, s)
    table = page[page.index("<h3>Human likeness"):]
    table = table[:table.index("</section>")]
    for joint, shift in zip(("hip", "knee", "ankle"), SHIFT, strict=True):
        cells = "<td>([^<]+)</td>" * 3
        row = re.search(rf"<tr><th>{joint} angle \[deg\]</th>{cells}", table)
        assert row is not None, joint
        assert float(row.group(2)) == pytest.approx(shift, abs=0.1)  # the offset
        assert float(row.group(3)) < 0.3  # gone with the offset
    assert "vertical force [BW]" in table and "knee moment [N·m/kg]" in table
    assert "Mean speed 1.20 m/s" in _visible(table)


def test_human_likeness_without_a_stride_says_so() -> None:
    page = _page()  # 2.5 cycles: no stride from cycle 3 on
    table = page[page.index("<h3>Human likeness"):]
    assert "no complete stride" in table[:table.index("</section>")]


def test_the_reading_says_what_disturbed_the_walk() -> None:
    from sagittal.sim.walk_setup import WalkConfig, walk_disturbances

    paper = walk_report.disturbance_sentence(walk_disturbances(WalkConfig()))
    assert paper == ("Disturbances (the paper's disturbances): the arms left out of the controller's "
                     "feedback design, held by their own servos; the controller's model 10 % heavier "
                     "than the body in every segment; a 5 ms sensor delay; 0.1° of measurement noise "
                     "(s.d., seed 0).")
    pushed = walk_disturbances(WalkConfig(disturbances="none", push_N_s=-4.0, push_time_s=1.5))
    assert walk_report.disturbance_sentence(pushed) == "Disturbances: a -4 N·s push at the hip at t = 1.5 s."
    assert walk_report.disturbance_sentence(walk_disturbances(WalkConfig(disturbances="none"))).startswith(
        "Nothing disturbed the walk")
    metrics = {**WALKED.metrics, "disturbances": walk_disturbances(WalkConfig())}
    s = walk_report.summary(dataclasses.replace(WALKED, metrics=metrics))
    assert paper in " ".join(t for t, _ in walk_report.reading(s))


def test_a_bounced_landing_is_a_caveat_of_the_reading() -> None:
    s = walk_report.summary(WALKED)
    assert "bounced" not in " ".join(t for t, _ in walk_report.reading(s))
    s["metrics"]["bounced_landings"] = [{"time_s": 1.982, "side": "right", "lifted_after_s": 0.006},
                                        {"time_s": 2.478, "side": "left", "lifted_after_s": 0.005}]
    caveats = [t for t, caveat in walk_report.reading(s) if caveat and "bounced" in t]
    assert caveats == ["2 landings bounced: the foot left the floor again within 50 ms (the first, the right "
                       "foot's at 1.982 s, after 6 ms)."]


def test_the_reading_and_a_table_say_where_the_tracking_error_is() -> None:
    """From the metrics' tracking by phase: the double supports' share of the ankles' squared
    error in the reading, and a table of every phase; without the metric, neither."""
    s = walk_report.summary(WALKED)
    s["metrics"].pop("tracking_by_phase_from_cycle_2", None)
    assert "double supports take" not in " ".join(t for t, _ in walk_report.reading(s))
    share = {"right_ankle": 0.574, "left_ankle": 0.561}
    by_phase = {
        "right_support": {"time_share": 0.81, "rms_error_deg": {"right_ankle": 0.9, "left_ankle": 1.1},
                          "squared_error_share": {"right_ankle": 0.426, "left_ankle": 0.439}},
        "double_support": {"time_share": 0.187, "rms_error_deg": {"right_ankle": 2.39, "left_ankle": 2.42},
                           "squared_error_share": share}}
    s["metrics"]["tracking_by_phase_from_cycle_2"] = by_phase
    sentences = [t for t, caveat in walk_report.reading(s) if "double supports take" in t and not caveat]
    assert sentences == ["The double supports take 19 % of the time from cycle 2 on and hold 57/56 % of the "
                         "ankles' squared error (right/left)."]
    page = _visible(_page(edit=lambda page_summary: page_summary["metrics"].update(
        tracking_by_phase_from_cycle_2=by_phase)))
    assert "Tracking error by support phase, from cycle 2 on" in page
    assert "2.39/2.42" in page and "57/56" in page and "—/—" in page  # the knees: not in these metrics
