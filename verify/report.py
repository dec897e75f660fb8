"""Text and JSON for every command and every kind: checks, sweeps and closed-form conditions.

The report reads only the shared types (:mod:`verify.verdicts`) and the
verifier's contract (:class:`verify.interface.Verifier`): labels of the verdict
keys, the kind's summary lines, the closed form. Lengths are mm, angles degrees;
numbers in text are rounded to what the brackets justify, and a proven end is
rounded inwards (towards where the verdict is proven), a refuted one outwards.
"""

from __future__ import annotations

import math

from verify.verdicts import EMPTY_AT_RESOLUTION, PROVEN, REFUTED, UNKNOWN

__all__ = ["check_text", "sweep_text", "conditions_text", "conditions_document", "answer_lines", "closed_form_findings"]

_SHORT = {PROVEN: "yes", REFUTED: "no", UNKNOWN: "?", EMPTY_AT_RESOLUTION: "empty?"}


def _digits(tolerance: float) -> int:
    return max(1, min(6, math.ceil(-math.log10(tolerance)) + 2))


def _round(value: float, digits: int, direction: str) -> str:
    """``value`` (mm) rounded ``"up"``, ``"down"`` or to nearest, to ``digits`` decimals."""
    f = 10.0**digits
    if direction == "up":
        value = math.ceil(value * f - 1e-9) / f
    elif direction == "down":
        value = math.floor(value * f + 1e-9) / f
    return f"{value:.{digits}f}"


# ------------------------------------------------------------------------------------------ check
def check_text(verifier, result) -> str:
    """The text of ``caging-verify check``: the setting, the kind's summary, one line per verdict."""
    s = verifier.scenario
    lines = [f"scenario {s.name}: {s.parameter} = {result.d:g} mm; {verifier.describe()}"]
    lines += [f"  {line}" for line in verifier.object_lines()]
    lines += [f"  {line}" for line in verifier.summary_lines(result)]
    lines.append(f"  ({verifier.method}, {result.seconds:.2f} s)")
    width = max(len(label) for label in verifier.labels.values()) + 2
    for key, label in verifier.labels.items():
        lines.append(f"  {label:<{width}} {result.verdict[key]:<9} {result.reasons[key]}")
    cf = result.closed_form
    if cf is not None:
        if not cf["applies"]:
            lines.append(f"  closed form: not applicable ({cf['reason']})")
        else:
            lines.append(
                f"  closed form ({cf['grasp_range']}): "
                + ("holds" if cf["grasp"] else "does not hold (a sufficient condition: it is then silent)")
                + f" at {result.d:g} mm"
            )
            lines += [f"  {line}" for line in closed_form_findings(verifier, result)]
    return "\n".join(lines)


def closed_form_findings(verifier, result) -> list[str]:
    """``FINDING:`` lines where the closed form claims a verdict at ``result.d`` that the check refuted.

    A closed form is a sufficient condition: where it holds, its verdict must hold. Each verdict it
    speaks of (:meth:`verify.interface.Verifier.closed_form_intervals`) is compared with the check's.
    """
    out = []
    for key, interval in verifier.closed_form_intervals().items():
        if interval.contains(result.d) and result.verdict.get(key) == REFUTED:
            label = verifier.labels.get(key, key)
            out.append(
                f"FINDING: the closed form holds at {result.parameter} = {result.d:g} mm "
                f"({interval.describe(result.parameter, digits=4)}) but {label} is refuted there: "
                f"{result.reasons.get(key, '')}"
            )
    return out


# ------------------------------------------------------------------------------------------ sweep
#: What narrows a bracket that a limit kept wide (the option or input to change), by :class:`~verify.verdicts.Limit`.
_REMEDIES = {
    "time limit": "raise --time-limit",
    "cell budget": "raise --max-refine (more split cells, and more halvings, for the cells that decide)",
    "box budget": "raise --max-refine (more boxes for the loop searches)",
    "resolution": "finer --resolution / --angle-resolution",
    "memory budget": "raise [grid] memory_budget_gb, or coarser cells",
    "polygonization error": "a finer outline (more segments; a finer DXF flattening or PNG mask): its error decides",
    "floating point": "none: the change is located to floating-point precision",
}


def sweep_text(sweep) -> str:
    """The text of ``caging-verify sweep``: rows, brackets, the closed-form comparison and the answer."""
    keys = list(sweep.labels)
    name = sweep.parameter
    lines = [f"scenario {sweep.scenario}: sweep of {name} (mm), {len(sweep.rows)} settings, {sweep.seconds:.1f} s"]
    lines += [f"  {line}" for line in sweep.object_lines]
    cols = [getattr(sweep.labels[k], "column", k[:6]) for k in keys]
    lines.append(f"  {name:>8}  {'closed form: cage soft grasp':<30}  numeric: {' '.join(cols)}")
    for r in sweep.rows:
        cf = r.closed_form
        if cf is None:
            cf_text = "-"
        elif not cf["applies"]:
            cf_text = "n/a"
        else:
            # A closed form is sufficient, not necessary: where it does not hold it says nothing.
            cf_text = " ".join("yes" if cf[k] else "silent" for k in ("rigid_caging", "soft_deformation", "grasp"))
        num = " ".join(f"{_SHORT.get(r.numeric[k], '?'):>{len(c)}}" for k, c in zip(keys, cols, strict=True))
        lines.append(f"  {r.d:>8.3f}  {cf_text:<30}  {num}")
    digits = _digits(sweep.tolerance)
    for side, ext in sweep.extension.items():
        where = "below its start" if side == "low" else "beyond its end"
        added = ", ".join(f"{d:g}" for d in ext["added"]) or "none"
        lines.append(
            f"  extended {where} (rows at {added} mm): "
            + ("the verdicts there are those that hold beyond it" if ext["settled"] else ext["why"])
        )
    lines.append("critical settings (the verdict changes inside [lo, hi], mm):")
    for b in sweep.critical.values():
        cells = "" if not b.finest_cell_mm else f"finest cells {b.finest_cell_mm:g} mm x {b.finest_cell_deg:g} deg, "
        if b.one_sided:
            end = b.proven_end
            verdict = b.v_hi if b.v_lo == EMPTY_AT_RESOLUTION else b.v_lo
            lines.append(
                f"  {b.name:<32} {verdict} at {end:.{digits}f}; not proven beyond (one-sided: "
                f"{EMPTY_AT_RESOLUTION} at {(b.lo if end == b.hi else b.hi):.{digits}f}, which is no proof)"
            )
        else:
            lines.append(
                f"  {b.name:<32} [{b.lo:.{digits}f}, {b.hi:.{digits}f}]  width {b.width:.{digits}f} mm  "
                f"({cells}{b.checks} checks)"
            )
        if b.limited_by and not b.one_sided and b.width > sweep.tolerance:
            remedy = _REMEDIES.get(str(b.limited_by), "")
            if str(b.limited_by) == "time limit" and sweep.time_limit is not None:
                remedy = f"raise --time-limit (it was {sweep.time_limit:g} s)"
            lines.append(
                f"    wider than {sweep.tolerance:g} mm: limited by the {b.limited_by}"
                + (f"; {remedy}" if remedy else "")
            )
    if sweep.closed_form_note:
        lines.append(f"closed form: not applicable ({sweep.closed_form_note})")
    if sweep.closed_form_range:
        g = sweep.closed_form_ranges.grasp
        lines.append(f"closed-form grasp range: {g.describe(name, digits=digits)} mm")
    for key, ends in sweep.conservativeness_by_verdict_mm.items():
        for end, v in ends.items():
            lines.append(
                f"  {key} {end} end gives away {v['at_least']:.{digits}f} .. {v['at_most']:.{digits}f} mm "
                "of the true range (closed form against the bracket)"
            )
    for f in sweep.findings:
        lines.append(f"  FINDING: {f}")
    for c in sweep.conservative:
        lines.append(f"  {c}")
    lines.append("answer:")
    lines += [f"  {line}" for line in answer_lines(sweep)]
    return "\n".join(lines)


_ANSWER_NAMES = {"rigid_caging": "rigid-part caging", "soft_deformation": "soft-part deformation", "grasp": "grasp"}


def _runs_of(intervals: list) -> list:
    """``intervals`` of one verdict grouped into their runs (pieces that tile one range, in order)."""
    runs: list = []
    for iv in intervals:
        if runs and runs[-1][-1].value == iv.value and abs(runs[-1][-1].hi - iv.lo) < 1e-9:
            runs[-1].append(iv)
        else:
            runs.append([iv])
    return runs


def _bracket_at(sweep, key: str, end: float, side: str):
    """The bracket of ``key`` whose decided end is ``end`` (mm), below (``side="lo"``) or above the range."""
    for b in sweep.critical.values():
        if b.key == key and not b.one_sided and abs((b.hi if side == "lo" else b.lo) - end) < 1e-9:
            return b
    return None


def _range_text(sweep, key: str, pieces: list, digits: int) -> tuple[str, bool]:
    """One proven range of ``key``: what is proven throughout and what only at the settings checked."""
    first, last = pieces[0], pieces[-1]
    covered = [iv for iv in pieces if iv.everywhere]
    start, end = " (the sweep's start; not checked below)", " (the sweep's end; not checked beyond)"
    lost = []
    lo_b, hi_b = _bracket_at(sweep, key, first.lo, "lo"), _bracket_at(sweep, key, last.hi, "hi")
    if lo_b is not None:
        lost.append(f"not at {_round(lo_b.lo, digits, 'down')}")
    if hi_b is not None:
        lost.append(f"lost by {_round(hi_b.hi, digits, 'up')}")
    tail = f"; {', '.join(lost)}" if lost else ""
    if not covered:
        lo_text = _round(first.lo, digits, "up") + (start if first.open_lo else "")
        hi_text = _round(last.hi, digits, "down") + (end if last.open_hi else "")
        return f"at the settings checked in [{lo_text}, {hi_text}] mm{tail}", False
    spans = " and ".join(
        f"[{_round(iv.lo, digits, 'up')}{start if iv.open_lo else ''}, "
        f"{_round(iv.hi, digits, 'down')}{end if iv.open_hi else ''}]"
        for iv in covered
    )
    extra = ""
    if len(covered) != len(pieces):
        lo_text = _round(first.lo, digits, "up") + (start if first.open_lo and not first.everywhere else "")
        hi_text = _round(last.hi, digits, "down") + (end if last.open_hi and not last.everywhere else "")
        extra = f", and at the settings checked out to [{lo_text}, {hi_text}]"
    return f"for every {sweep.parameter} in {spans} mm{extra}{tail}", True


def answer_lines(sweep) -> list[str]:
    """One rounded line per common verdict: where it is proven throughout, where at checked settings, where lost.

    A proven end is rounded inwards (into the range where the verdict is proven), an end where it is lost
    outwards, and "gives away at most" upwards, to the decimals that the bisection tolerance justifies.
    """
    digits = _digits(sweep.tolerance)
    out = []
    step = min((b.d - a.d for a, b in zip(sweep.rows, sweep.rows[1:], strict=False)), default=None)
    checked_only = everywhere = False
    for key in ("rigid_caging", "soft_deformation", "grasp"):
        label = _ANSWER_NAMES[key]
        runs = [r for r in _runs_of([iv for iv in sweep.intervals if iv.key == key]) if r[0].value == PROVEN]
        if not runs:
            unknown = [r for r in sweep.rows if r.numeric[key] == UNKNOWN]
            if len(unknown) == len(sweep.rows) and unknown:
                why = unknown[0].unknown_reasons.get(key, "")
                out.append(
                    f"{label}: unknown at every setting checked"
                    + (f" (at {unknown[0].d:g} mm: {why})" if why else "")
                    + "; finer --resolution / --angle-resolution or a larger --max-refine may decide it"
                )
            else:
                out.append(f"{label}: proven at no setting checked")
            continue
        parts = []
        for pieces in runs:
            text, covered = _range_text(sweep, key, pieces, digits)
            parts.append(text)
            everywhere |= covered
            checked_only |= not all(iv.everywhere for iv in pieces)
        line = f"{label} proven {'; and '.join(parts)}"
        cons = sweep.conservativeness_by_verdict_mm.get(key)
        if cons and sweep.closed_form_ranges is not None:
            interval = getattr(sweep.closed_form_ranges, key)
            most = max(v["at_most"] for v in cons.values())
            line += (
                f"; closed form {interval.describe(sweep.parameter, digits=digits)} gives away at most "
                f"{_round(max(most, 0.0), max(1, digits - 1), 'up')} mm"
            )
        out.append(line)
    argument = sweep.coverage.get("argument")
    if everywhere and argument:
        out.append(f'("for every": proven over the whole interval, since {argument})')
    if checked_only and step:
        why = "" if argument else "; this kind has no argument between the settings it checks"
        out.append(
            f'("at the settings checked": the rows every {step:g} mm and the bisection points, '
            f"not the settings between them{why})"
        )
    return out


# ------------------------------------------------------------------------------------------ conditions
def conditions_document(verifier) -> dict:
    """The JSON of ``caging-verify conditions``: closed-form ranges (mm), or why they do not apply."""
    s = verifier.scenario
    doc = {
        "scenario": s.name,
        "kind": verifier.kind,
        "parameter": s.parameter,
        "unit": "mm",
        "closed_form": s.closed_form,
        "applies": None,
        "not_applicable_reason": None,
    }
    note = verifier.closed_form_note()
    ranges = verifier.closed_form()
    if s.closed_form:
        doc["applies"] = note is None
        doc["not_applicable_reason"] = note
    if ranges is not None:
        doc.update(ranges.to_dict())
    known = verifier.known_conditions()
    if known is not None:
        doc["known"] = known
    doc["paper_setting"] = s.paper_setting
    doc["paper_setting_in_grasp_range"] = (
        None if s.paper_setting is None or ranges is None else ranges.grasp.contains(s.paper_setting)
    )
    return doc


def conditions_text(verifier) -> str:
    """The text of ``caging-verify conditions``."""
    s = verifier.scenario
    lines = [f"scenario {s.name}: {s.description}"]
    note = verifier.closed_form_note()
    ranges = verifier.closed_form()
    if note is not None:
        lines.append(f"closed form {s.closed_form!r}: not applicable here ({note})")
    if ranges is not None:
        name = ranges.parameter
        lines.append(f"closed-form sufficient conditions on {name} (mm):")
        for label, interval in (
            ("rigid-part caging", ranges.rigid_caging),
            ("soft-part deformation", ranges.soft_deformation),
            ("grasp (both)", ranges.grasp),
        ):
            bind = "; ".join(
                b
                for b in (
                    f"lower: {interval.lower_binding}" if interval.lower_binding else "",
                    f"upper: {interval.upper_binding}" if interval.upper_binding else "",
                )
                if b
            )
            lines.append(f"  {label:<22} {interval.describe(name):<28} {('[' + bind + ']') if bind else ''}")
        if s.paper_setting is not None:
            inside = "inside" if ranges.grasp.contains(s.paper_setting) else "OUTSIDE"
            lines.append(f"  paper's setting        {name} = {s.paper_setting:.1f} ({inside} the grasp range)")
        lines += [f"  note: {n}" for n in ranges.notes]
    known = verifier.known_conditions()
    if known is not None:
        lines.append("  known in closed form (the paper gives none):")
        for key, entry in known.items():
            if key == "notes":
                lines += [f"  note: {n}" for n in entry]
                continue
            for what, bound in entry.items():
                kind = {"necessary": "NECESSARY (not sufficient):", "sufficient": "SUFFICIENT:"}.get(what, what)
                parts = []
                if bound.get("upper") is not None:
                    parts.append(f"{s.parameter} {'<=' if bound.get('upper_inclusive') else '<'} {bound['upper']:.1f}")
                if bound.get("lower") is not None:
                    parts.append(f"{s.parameter} {'>=' if bound.get('lower_inclusive') else '>'} {bound['lower']:.1f}")
                label = verifier.labels.get(key, key).split(" (")[0]
                lines.append(f"  {label:<22} {kind} {' and '.join(parts)}  [{bound.get('binding')}]")
    if ranges is None and known is None and note is None:
        lines.append(
            "  the paper gives no closed form for this scenario; the numeric ranges: "
            f"caging-verify sweep {s.command_argument}"
        )
    return "\n".join(lines)
