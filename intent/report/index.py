"""The landing page ``index.html``: the links to the reports, their headline numbers, the claims
table, the paper beside this run, the claims on real recordings, and ``claims.json``."""
from __future__ import annotations

import datetime as _dt
import html
import json
import os
from pathlib import Path

from ..config import (INTERACTIVE_NOTEBOOKS, REPORTS_DIR, RUN_PARAMS, git_commit, is_scenario,
                      package_version)
from ..study import plots
from ..study.claims import (EXPLANATIONS, evaluate_claims, paper_numbers, side_by_side,
                            verdict_counts)
from ..study.worlds import attach_worlds, seed_spread_text, worlds_text
from ..study.run import jsonable, read_report_docs
from .provenance import cache_text, models_html
from .results import RunResult


#: the landing page's style sheet
INDEX_CSS = """body { font-family: sans-serif; max-width: 80em; margin: 1em auto; padding: 0 1em; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em 0; }
td, th { border: 1px solid #bbb; padding: 0.3em 0.6em; vertical-align: top; text-align: left; }
th { background: #eee; }
td.yes { background: #d8f5d0; font-weight: bold; } td.no { background: #f9d0d0; font-weight: bold; }
td.ni { background: #fbeec2; font-weight: bold; }
td.na { background: #eee; } td.meta { color: #555; font-size: 0.85em; }
tr.fail td { background: #fde; }
.banner { border: 2px solid #d08a00; background: #fff4e5; padding: 0.6em 1em; }
.failbanner { border: 3px solid red; background: #fdd; padding: 0.6em 1em; font-weight: bold; }
"""


#: version of claims.json: 2 added this field and each claim's ``refused_controls`` (controls
#: that cannot rank sequences, refused by name; the claim is then not available); 3 each
#: claim's ``anticipation`` (the same fields on the view before arrival, or None and
#: ``anticipation_why``) and ``verdicts_anticipation``; 4 each claim's ``worlds`` (its counts
#: over the family of simulated worlds of report 10, at the top level for the paper's view and
#: inside ``anticipation`` for the view before arrival; None without that report); 5 the
#: ``real_claims`` rows' ``anticipation`` (on the simulated side and on every real place)
CLAIMS_SCHEMA_VERSION = 5
#: the notebook whose headline holds the claims over the family of worlds
WORLDS_NOTEBOOK = "10-worlds"


def read_headlines(out_dir: Path | str = REPORTS_DIR) -> dict[str, dict]:
    """The reports' documents in ``out_dir`` (:func:`intent.study.run.read_report_docs`)."""
    return read_report_docs(out_dir)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.3f}"
    if isinstance(v, list):
        return ", ".join(_fmt(x) for x in v)
    return html.escape(str(v))


def _summary_text(h: dict) -> str:
    """The headline's ``summary`` (a dict or a sentence); else its first scalar entries."""
    summary = h.get("summary") if isinstance(h, dict) else None
    if isinstance(summary, dict):
        return "; ".join(f"{html.escape(str(k))}: {_fmt(v)}" for k, v in summary.items())
    if summary:
        return html.escape(str(summary))
    scal = [(k, v) for k, v in (h or {}).items() if isinstance(v, (int, float, str))][:4]
    return "; ".join(f"{html.escape(str(k))}: {_fmt(v)}" for k, v in scal)


_VERDICT_CLASS = {"holds": "yes", "fails": "no", "not informative": "ni",
                  "not available": "na"}


def _claim_row(c: dict, heads: dict) -> str:
    src = c.get("notebook") or ""
    link = f'<a href="{src}.html">{src}</a>' if src in heads else html.escape(src)
    diff = c.get("difference")
    inside = c.get("paper_in_ci")
    dtxt = "" if diff is None else f"{diff:+.3f}"
    if c.get("ci"):
        dtxt += (f"; CI {c['ci'][0]:.3f}-{c['ci'][1]:.3f}: paper "
                 + ("inside" if inside else "outside"))
    v = c.get("verdict", "not available")
    why = f'<br><span class="meta">{html.escape(c["why"])}</span>' if c.get("why") else ""
    why += _worlds_html(c.get("worlds"), c.get("worlds_not_computed"))
    spread = seed_spread_text(c.get("seed_noise"))
    if spread:
        why += f'<br><span class="meta worlds">{html.escape(spread)}</span>'
    return (f'<tr><td>{html.escape(str(c["id"]))}</td><td>{html.escape(c["claim"])}</td>'
            f'<td>{html.escape(c["measured_text"])}</td>'
            f'<td>{html.escape(c["paper_text"])}</td><td class="meta">{html.escape(dtxt)}</td>'
            f'<td class="meta">{_controls_text(c)}</td><td class="{_VERDICT_CLASS.get(v, "na")}">'
            f'{html.escape(v)}{why}</td>{_anticipation_cells(c)}'
            f'<td class="meta">{html.escape(c["rule"])}</td><td>{link}</td></tr>')


def _worlds_html(w: dict | None, not_computed: str | None = None) -> str:
    """The verdict cell's line on the family of worlds (report 10)."""
    if not_computed:
        return f'<br><span class="meta worlds">worlds: not computed ({html.escape(not_computed)})</span>'
    if not w:
        return ""
    return f'<br><span class="meta worlds">{html.escape(worlds_text(w))}</span>'


def _controls_text(c: dict) -> str:
    return "<br>".join(
        f"{html.escape(x['name'])}: {html.escape(x.get('text') or _fmt(x.get('measured')))} "
        f"&rarr; rule {'holds' if x['rule_holds'] else 'fails'}"
        for x in c.get("controls", []) if x.get("rule_holds") is not None) or "none computed"


def _anticipation_cells(c: dict) -> str:
    """The claim's reading on the anticipation view: measured and controls, then its verdict
    (or why it has none)."""
    a = c.get("anticipation")
    if not a:
        return (f'<td class="meta" colspan="2">no reading before arrival: '
                f'{html.escape(c.get("anticipation_why") or "not computed")}</td>')
    v = a.get("verdict", "not available")
    zero = ", ".join(a.get("zero_by_construction") or [])
    why = f'<br><span class="meta">{html.escape(a["why"])}</span>' if a.get("why") else ""
    why += _worlds_html(a.get("worlds"))
    return (f'<td class="meta">{html.escape(a.get("measured_text") or "")}<br>controls: '
            f'{_controls_text(a)}' + (f"<br>zero before arrival by construction: "
                                      f"{html.escape(zero)}" if zero else "") +
            f'</td><td class="{_VERDICT_CLASS.get(v, "na")}">{html.escape(v)}{why}</td>')



def _claims_intro(claims: list[dict], counts: dict) -> str:
    """The paragraph above the claims table: the verdicts on both views and how to read them."""
    paper_counts = ", ".join(f"<b>{n}</b> {html.escape(v)}" for v, n in counts.items())
    view_counts = ", ".join(
        f'<b>{n}</b> {html.escape(v if v != "none" else "without such a reading")}'
        for v, n in verdict_counts(claims, anticipation=True).items() if n)
    return f"""<p id="verdict-counts">{len(claims)} claims: {paper_counts}; judged again on the
samples before the person's arrival within 1 m (the anticipation view, report 04):
{view_counts}.
A claim <b>holds</b> only if its rule holds on this study's numbers <i>and fails on every
control</i> (random scores, time since the sequence began, distance alone, the closest approach,
the time spent within 1 m or standing still there so far: numbers that could have produced the
result by accident, computed from the same samples and folds); when a control passes too, the
claim is <b>not informative</b>. Before arrival the presence controls are zero by construction
and are named, not counted. "About X" is two-sided. Every value
is read from the headline JSON that the notebooks write in their last cell
(<a href="claims.json">claims.json</a> holds this table); the paper's values come from
<code>intent.study.paper</code>, the rules and tolerances from
<code>intent.study.claims</code>.</p>
{_worlds_paragraph(claims)}"""


def _glance_html(claims: list[dict], counts: dict) -> str:
    """The first screen's verdict counts, on both views, linking to the full claims table
    (the reports and their headline numbers follow right below)."""
    view = verdict_counts(claims, anticipation=True)
    def line(c):
        return ", ".join(f"<b>{n}</b> {html.escape(v if v != 'none' else 'no such reading')}"
                         for v, n in c.items() if n)
    return f"""<p id="glance"><b>{len(claims)} claims of the paper</b> checked on this run
(<a href="#claims-section">the full table</a>): on the paper's protocol {line(counts)}; before
the person's arrival within 1 m (the anticipation view) {line(view)}. A claim holds only where
its rule fails on every control.</p>"""


def _worlds_paragraph(claims: list[dict]) -> str:
    """What a verdict on simulated data does and does not tell about the paper, and how to read
    "holds in k of N worlds" (report 10)."""
    n = next((c["worlds"]["n"] for c in claims if c.get("worlds")), None)
    family = (f'Under each verdict, "holds in k of N worlds" (<a href="{WORLDS_NOTEBOOK}.html">'
              f"report 10</a>, N = {n}) judges the claim again in worlds drawn over the plausible "
              "range of every simulator assumption a claim can depend on (report 00 lists them, "
              "each with its source and the claims it was set with in view), at a reduced "
              "protocol with its own simulation and training seeds; beside k of N is the 95% "
              "Clopper-Pearson interval of the share of worlds in which the claim holds (with "
              "few worlds it is wide: N of N does not mean always); "
              "\"decided by\" names, among the assumptions the claim's scenarios read, the one "
              "whose value predicts the claim's statistic across the worlds beyond what "
              "permuting the worlds gives, after Benjamini-Hochberg control over every claim "
              "and view tested (q), and only for a claim whose verdict turns across the worlds."
              if n else "Report 10 (the claims over a family of simulated worlds) did not run.")
    return f"""<p id="worlds-paragraph"><b>What a verdict on simulated data tells.</b> Every
verdict here is measured in the simulator's default world, one world we designed; some of its
parameters were set with a verdict in view. {family} A verdict that holds in the default world
and in most worlds of the family is robust to what we do not know about the paper's scene,
within those ranges; one that changes across the family is a property of our assumptions, not
of the paper's method, and the deciding assumption says which fact about the real scene would
settle it. Neither tells whether the paper's result holds on the paper's recordings: only real
recordings can (the real-data table below).</p>"""

def _disagreement_html(claims: list[dict], numbers: list[dict]) -> str:
    """The index section "Where this study disagrees with the paper": every claim that fails or
    is not informative, and every paper number outside our interval, with the explanation of
    :data:`intent.study.claims.EXPLANATIONS` where one is known."""
    items = []
    for c in claims:
        if c.get("verdict") in ("fails", "not informative"):
            d = c.get("difference")
            dt = "" if d is None else f" (measured - paper = {d:+.3f})"
            items.append(f'<li><b>Claim {html.escape(str(c["id"]))}</b>, '
                         f'{html.escape(c["verdict"])}: {html.escape(c["claim"])}. Measured '
                         f'{html.escape(c["measured_text"])}{html.escape(dt)}; paper: '
                         f'{html.escape(c["paper_text"])}. {html.escape(c.get("why") or "")} '
                         f'<i>{html.escape(EXPLANATIONS.get(str(c["id"]), ""))}</i></li>')
    outside = [n for n in numbers if n.get("inside") is False]
    ntab = "".join(f'<tr><td>{html.escape(n["what"])}</td><td>{n["paper"]:.3f}</td>'
                   f'<td>{n["measured"]:.3f}</td><td>{n["ci"][0]:.3f}-{n["ci"][1]:.3f}</td>'
                   f'<td>{n["difference"]:+.3f}</td></tr>' for n in outside)
    with_ci = sum(n.get("inside") is not None for n in numbers)
    return f"""<h2 id="disagreement">Where this study disagrees with the paper</h2>
<p>{len(items)} claims fail or are not informative; {len(outside)} of the {with_ci} paper numbers
measured with an interval lie outside our 95% CI.</p>
<ul>{''.join(items) or '<li>none</li>'}</ul>
<table id="outside-ci"><tr><th>paper number</th><th>paper</th><th>measured</th><th>our 95% CI</th>
<th>difference</th></tr>{ntab or '<tr><td colspan="5">none</td></tr>'}</table>"""


REAL_NOTEBOOK = "08-real-recordings"


def real_claims(plain: dict) -> tuple[list[dict], dict]:
    """The position-only claims on the real places of :data:`REAL_NOTEBOOK`'s headline beside
    the same claims on the simulated notebooks of this run (:func:`intent.study.claims.side_by_side`).
    ``plain``: notebook -> headline. Returns ``(rows, real headline)``; no rows without places."""
    real = plain.get(REAL_NOTEBOOK) or {}
    places = {name: v.get("claims_headlines") or {}
              for name, v in (real.get("places") or {}).items()}
    if not places:
        return [], real
    sim = {k: v for k, v in plain.items() if k != REAL_NOTEBOOK}
    return side_by_side(sim, places), real


def _verdict_cell(row: dict) -> str:
    v = row.get("verdict", "not available")
    why = f'<br><span class="meta">{html.escape(row["why"])}</span>' if row.get("why") else ""
    ctl = "<br>".join(
        f"{html.escape(x['name'])}: {html.escape(x.get('text') or _fmt(x.get('measured')))} "
        f"&rarr; rule {'holds' if x['rule_holds'] else 'fails'}"
        for x in row.get("controls", []) if x.get("rule_holds") is not None) or "none computed"
    return (f'<td>{html.escape(row.get("measured_text", ""))}<br><span class="meta">controls: '
            f'{ctl}</span></td><td class="{_VERDICT_CLASS.get(v, "na")}">{html.escape(v)}{why}'
            '</td>')


def _view_cell(row: dict) -> str:
    """A claim's reading before arrival within 1 m (the anticipation view), compact."""
    a = row.get("anticipation") or {}
    v = a.get("verdict") or "no reading"
    return (f'<td class="{_VERDICT_CLASS.get(v, "na")}">{html.escape(v)}<br><span class="meta">'
            f'{html.escape(a.get("measured_text") or row.get("anticipation_why") or "")}'
            '</span></td>')


def _bags_html(real: dict) -> str:
    """The ROS4HRI bags' AUROCs (report 08) as a short table beside the places."""
    bags = (real.get("ros4hri") or {}).get("auroc") or {}
    if not bags:
        return ""
    body = "".join(f"<tr><td>{html.escape(k)}</td><td>{_fmt(v)}</td></tr>"
                   for k, v in bags.items())
    what = html.escape(str((real.get("ros4hri") or {}).get("what") or "AUROC"))
    return (f'<p>The real robot beside the places: the ROS4HRI engagement bags ({what}), '
            'the engagement baseline beside distance alone and random scores.</p>'
            f'<table id="real-bags"><tr><th>score</th><th>AUROC</th></tr>{body}</table>')


def _real_claims_html(rows: list[dict], real: dict, heads: dict) -> str:
    """The index section "on real recordings": one row per position-only claim, the simulated
    verdict of this run beside the verdict on each real place, and the left-out places."""
    link = (f'<a href="{REAL_NOTEBOOK}.html">{REAL_NOTEBOOK}</a>' if REAL_NOTEBOOK in heads
            else REAL_NOTEBOOK)
    head = f'<h2 id="real">The paper\'s position-only claims on real recordings ({link})</h2>'
    left = "".join(f"<li>{html.escape(str(x.get('place')))} ({html.escape(str(x.get('recording')))})"
                   f": {x.get('sequences')} sequences, {x.get('positives')} positive &mdash; "
                   f"{html.escape(str(x.get('status')))}</li>" for x in real.get("left_out") or [])
    left = f"<p>Places left out:</p><ul>{left}</ul>" if left else ""
    if not rows:
        why = real.get("skipped") or ("the report on real recordings was not part of this run"
                                      if not real else "no place qualified")
        return f'{head}<p id="real-claims-none">Not computed: {html.escape(str(why))}.</p>{left}'
    places = list(rows[0]["places"])
    def count_text(n):
        c = real["places"][n].get("counts") or {}
        view = c.get("positives_before_arrival")
        return (f"{html.escape(n)}: {c.get('sequences')} sequences, {c.get('positives')} positive"
                + (f" ({view} with a sample before arrival)" if view is not None else ""))

    counts = "; ".join(count_text(n) for n in places)
    th = "".join(f"<th>{html.escape(n)}: measured, controls</th><th>{html.escape(n)}: verdict</th>"
                 f"<th>{html.escape(n)}: before arrival</th>" for n in places)
    body = "".join(
        f'<tr><td>{html.escape(str(r["id"]))}</td><td>{html.escape(r["claim"])}</td>'
        f'{_verdict_cell(r["simulated"])}{_view_cell(r["simulated"])}'
        + "".join(_verdict_cell(r["places"][n]) + _view_cell(r["places"][n]) for n in places)
        + f'<td class="meta">{html.escape(r["rule"])}</td></tr>' for r in rows)
    transfer = real.get("transfer_summary")
    transfer = f"<p>Transfer between places: {html.escape(transfer)}</p>" if transfer else ""
    return f"""{head}
<p>The claims that need positions only, computed by the same rules and controls on people
recorded in public places (no orientation: f1 distance and f3 position only; claim 1's positive
control is the static models on f3 instead of f5). Places studied: {counts}. Beside each, the
verdict of the simulated study of this run. Every verdict is given twice: on the paper's
protocol and before arrival within 1 m (the anticipation view).</p>
<table id="real-claims"><tr><th>#</th><th>claim of the paper</th><th>simulated: measured,
controls</th><th>simulated: verdict</th><th>simulated: before arrival</th>{th}<th>rule</th></tr>
{body}
</table>{transfer}{_bags_html(real)}{left}"""


def _kept_link(name: str, result: RunResult | None) -> str:
    """The link to a notebook's previous report, kept because this run did not replace it."""
    kept = (getattr(result, "kept", None) or {}) if result else {}
    if name not in kept:
        return ""
    k = kept[name]
    return (f'; <a href="{name}.html">the previous report</a> (run '
            f'{html.escape(str(k.get("run_id")))}, commit {html.escape(str(k.get("commit")))}, '
            f'the same parameters) is kept')


#: the reports that measure anticipation as a robot meets people, and the model each headlines
MEETING_REPORTS = (("04-sequence-level", "lstm_f5"), ("06-robot-scenarios", "lstm_f5"),
                   ("09-anticipation", "lstm_f3"))


def _meeting_html(plain: dict) -> str:
    """The anticipation figures per place (:func:`intent.study.meeting.findings_markdown`) as
    a table, report by report: the headline model (the one each report summarises, else that of
    :data:`MEETING_REPORTS`) beside random and the best training-free control."""
    from ..study import meeting

    head, body = None, []
    for nb, default in MEETING_REPORTS:
        h = plain.get(nb) or {}
        recs = [x for x in h.get("anticipation") or [] if isinstance(x, dict)]
        if not recs:
            continue
        summ = h.get("anticipation_summary") or {}
        models = {p: ((summ.get(p) or {}).get("model") or {}).get("predictor") or default
                  for p in dict.fromkeys(x["place"] for x in recs)}
        lines = meeting.findings_markdown(recs, models).splitlines()
        head = [c.strip() for c in lines[0].strip("|").split("|")]
        body += ["<tr>" + "".join(f"<td>{html.escape(c.strip())}</td>"
                                  for c in ln.strip("|").split("|")) + "</tr>"
                 for ln in lines[2:]]
    if head is None:
        return ""
    return (f'<h2 id="anticipation">Anticipation as a robot meets people</h2><p>Every person '
            f'scored at every sample: matched AUROC (2 s windows; chance 0.5) and the share of '
            f'interacting people alarmed at least h s before arrival within 1 m at the threshold '
            f'where 10 % of the passers-by get an alarm, for the headline model, random (mean of '
            f'100 draws) and the best training-free control (reports 04, 06, 08).</p>'
            f'<table id="meeting"><tr>{"".join(f"<th>{html.escape(c)}</th>" for c in head)}'
            f'</tr>{"".join(body)}</table>')


def _report_rows(heads: dict, result: RunResult | None) -> list[str]:
    """The rows of the reports table: a link, the headline numbers and the files of each report
    (or why it failed / was not run), then the interactive notebooks."""
    rows = []
    outside = [n for n in (result.kept_outside if result else []) if n in heads]
    names = (sorted([r.name for r in result.results] + result.not_run + outside) if result
             else sorted(heads))
    for name in names:
        r = next((x for x in (result.results if result else []) if x.name == name), None)
        h = heads.get(name, {}).get("headline", {})
        summ = _summary_text(h)
        if r is not None and r.ok or (r is None and name in heads
                                      and (result is None or name in outside)):
            k = (result.kept or {}).get(name) if result else None
            size = (f"{r.html_bytes / 1e6:.2f} MB, {r.seconds:.0f} s" if r else
                    f"kept from run {html.escape(str(k.get('run_id')))}, commit "
                    f"{html.escape(str(k.get('commit')))} (not in this run)" if k else "")
            head = heads.get(name, {})
            cache = cache_text(head, None).lstrip("; ")
            csvs = [t for t in head.get("tables") or [] if t.get("file")]
            files = [f'<a href="{name}.json">headline JSON</a>']
            if csvs:
                files.append(f'{len(csvs)} tables as CSV: ' + ", ".join(
                    f'<a href="{html.escape(t["file"])}">{t["number"]}</a>' for t in csvs))
            skipped = "".join(f'<br><i>skipped: {html.escape(t)}</i>'
                              for t in head.get("skipped") or [])
            rows.append(f'<tr><td><a href="{name}.html">{name}</a></td><td>{summ}{skipped}</td>'
                        f'<td class="meta">{"; ".join(files)}</td>'
                        f'<td class="meta">{size}{"; " + cache if cache else ""}</td></tr>')
        elif r is not None:
            rows.append(f'<tr class="fail"><td>{name} (<a href="{name}.FAILED.html">failed run'
                        f'</a>){_kept_link(name, result)}</td><td>FAILED: '
                        f'{html.escape(r.error)}</td><td></td><td></td></tr>')
        else:
            rows.append(f'<tr class="fail"><td>{name}{_kept_link(name, result)}</td><td>not run '
                        f'(an earlier notebook failed)</td><td></td><td></td></tr>')
    for name in INTERACTIVE_NOTEBOOKS:
        rows.append(f'<tr id="explorer"><td>{name} (interactive)</td><td>Not exported: sliders '
                    f'for the decision threshold and the distance bins redraw precision, recall, '
                    f'advance time and the per-bin AUROC grid from the cached predictions. Open '
                    f'it with <code>make lab</code>, then <code>{name}.py</code>, and run all '
                    f'cells.</td><td></td><td></td></tr>')
    return rows


def _banners(params: dict, ok: bool) -> tuple[str, str]:
    """The data banner (simulated or which recording) and the status lines (failed, quick)."""
    simulated = is_scenario(params.get("DATA", "coffee")) if params else True
    banner = ("All results are computed on SIMULATED data (intent.simulate): the paper's "
              "recordings were never published." if simulated else
              f"Results computed on the recording {html.escape(str(params.get('DATA')))}.")
    status = ("" if ok else '<p class="failbanner">THIS RUN FAILED: the reports below are '
              'incomplete; see the failed notebook.</p>')
    if params.get("QUICK"):
        status += ('<p class="failbanner" style="border-color:#d08a00;background:#fff4e5">QUICK '
                   'MODE: small data, few folds and runs (a smoke test of the whole study); '
                   'the claims below are indicative only. The full run: make reproduce.</p>')
    return banner, status


PAPER_FIG_CAPTION = ("Every number the paper reports (Table 2, the waiter days, the transfer "
                     "to the information robot) against this run's value, with our 95% "
                     "bootstrap intervals; on the dashed identity line the two agree.")


def build_index(out_dir: Path | str, result: RunResult | None = None,
                run: dict | None = None) -> Path:
    """Write ``index.html`` (links, headline numbers, claims table) and ``claims.json``."""
    out_dir = Path(out_dir)
    heads = read_headlines(out_dir)
    if result is not None:  # the headlines of this run count, and the kept reports of the
        # notebooks it left out (--only)
        heads = {k: v for k, v in heads.items() if v.get("run_id") == result.run_id
                 or k in result.kept_outside}
    plain = {k: v.get("headline", {}) for k, v in heads.items()}
    claims = attach_worlds(evaluate_claims(plain), plain.get(WORLDS_NOTEBOOK))
    numbers = paper_numbers(plain)
    rclaims, real = real_claims(plain)
    run = run or {"run_id": "?", "version": package_version(), "commit": git_commit(),
                  "date": _dt.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z")}
    params = result.params if result else next(
        ({k: v for k, v in h.get("params", {}).items() if k in RUN_PARAMS}
         for h in heads.values()), {})
    ok = result.ok if result else True
    (out_dir / "claims.json").write_text(json.dumps(jsonable(
        {"schema_version": CLAIMS_SCHEMA_VERSION, "run_id": run["run_id"], "params": params,
         "complete": ok, "claims": claims, "verdicts": verdict_counts(claims),
         "verdicts_anticipation": verdict_counts(claims, anticipation=True),
         "paper_numbers": numbers, "real_claims": rclaims}), indent=1))
    rows = _report_rows(heads, result)
    crow = [_claim_row(c, heads) for c in claims]
    # the paper beside us: every number it reports against this run's
    pfig = plots.paper_vs_ours_figure(plain)
    paper_fig = "" if pfig is None else ('<h2 id="paper-vs-ours">The paper beside this run</h2>'
                                         + plots.figure_html(pfig, PAPER_FIG_CAPTION, 1))
    counts = verdict_counts(claims)
    disagree = _disagreement_html(claims, numbers)
    banner, status = _banners(params, ok)
    timing = f"{result.seconds:.0f} s" if result else "?"
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>intent: study reports</title>
<meta name="intent-commit" content="{html.escape(run['commit'])}">
<style>
{INDEX_CSS}</style></head><body>
<h1>Self-supervised prediction of the intention to interact: reproduction reports</h1>
<p>Abbate, Giusti, Schmuck, Celiktutan, Paolillo (2023), re-run by the <code>intent</code> package.</p>
<div class="banner"><b>{banner}</b><br>
Parameters: {', '.join(f'<code>{k}={html.escape(repr(v))}</code>' for k, v in params.items())};
package intent {html.escape(run['version'])}, git commit <code>{html.escape(run['commit'])}</code>;
run {html.escape(run['date'])} (id <code>{html.escape(run['run_id'])}</code>), {timing} in total.
{('<br>' + html.escape(run['arithmetic'])) if run.get('arithmetic') else ''}
{models_html(run.get('models')).replace('<li>', '<br>').replace('</li>', '')}</div>
{status}
{_glance_html(claims, counts)}
<h2>Reports</h2>
<table id="reports"><tr><th>report</th><th>headline numbers</th><th>data files</th>
<th>size, runtime, cache</th></tr>
{''.join(rows)}
</table>
<p class="failbanner" id="commit-warning" style="border-color:#d08a00;background:#fff4e5">
Rendered from git commit <code>{html.escape(run['commit'])}</code>. This page is static: if the
code has changed since (<code>python -m intent.report --check</code> compares this commit with
your checkout and lists the changed files; <code>git rev-parse --short HEAD</code> shows yours),
these reports are older than the code: run <code>make reproduce</code>.</p>
<h2 id="claims-section">Claims of the paper, checked on this run</h2>
{_claims_intro(claims, counts)}
<table id="claims"><tr><th>#</th><th>claim of the paper</th><th>measured in this run</th>
<th>paper</th><th>difference; paper in our 95% CI</th><th>controls (rule on each)</th>
<th>verdict</th><th>before arrival: measured, controls</th><th>verdict before arrival</th>
<th>rule</th><th>report</th></tr>
{''.join(crow)}
</table>
{paper_fig}
{_meeting_html(plain)}
{_real_claims_html(rclaims, real, heads)}
{disagree}
</body></html>
"""
    tmp = out_dir / "index.html.tmp"
    tmp.write_text(page)
    os.replace(tmp, out_dir / "index.html")
    return out_dir / "index.html"
