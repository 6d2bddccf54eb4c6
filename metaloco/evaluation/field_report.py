"""The field test in reports: a table per task (terrain, yaw, lateral, forward, gaits, stand, sequence), the success
against terrain level plot, and the terminal summary of ``eval --protocol field``. Cells are mean ± std over a
group's seeds."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from metaloco.robots.spec import real_proportions
from metaloco.terrain.scenes import KINDS, SLOPE_KINDS

Groups = dict[str, list[dict]]  # label -> evaluations (eval.json contents)
FIELD_PLOT = "field_terrain.png"
FALLS_PLOT = "field_gait_falls.png"


def _cell(values: list, digits: int) -> str:
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.{digits}f}"
    return f"{np.mean(values):.{digits}f} ± {np.std(values):.{digits}f}"


def _falls(rows: list[dict]) -> str:
    total: dict[str, int] = {}
    for r in rows:
        for cause, n in r["falls"].items():
            total[cause] = total.get(cause, 0) + n
    return ", ".join(f"{n} {cause}" for cause, n in sorted(total.items(), key=lambda kv: -kv[1])) or "-"


def _rows(groups: Groups, name: str) -> dict[str, list[dict]]:
    """Per group, its evaluations' rows called ``name``."""
    return {label: [r for e in evs if "field" in e["protocols"] for r in e["protocols"]["field"]["rows"]
                    if r["name"] == name] for label, evs in groups.items()}


def _names(groups: Groups, group: str) -> list[str]:
    first = next(e for evs in groups.values() for e in evs if "field" in e["protocols"])
    return [r["name"] for r in first["protocols"]["field"]["rows"] if r["group"] == group]


def _table(title: str, header: list[str], lines: list[list[str]]) -> str:
    out = [f"#### {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(cells) + " |" for cells in lines]
    return "\n".join(out) + "\n"


def _level_label(row: dict) -> str:
    if row["kind"] in SLOPE_KINDS:
        return f"{row['level']:g} deg"
    if row["kind"] == "flat":
        return "-"
    return f"{row['level']:g} h0 ({100 * row['feature_height_m']:.1f} cm)"


def field_tables(groups: Groups) -> str:
    """Markdown: the field test's tables for every group that has one."""
    if not any("field" in e["protocols"] for evs in groups.values() for e in evs):
        return ""
    first = next(e for evs in groups.values() for e in evs if "field" in e["protocols"])["protocols"]["field"]
    parts = [f"### Field test ({first['episodes_per_row']} episodes per row)", ""]
    deployed = {label: [r for e in evs if "deployed" in e["protocols"].get("field", {})
                        for r in e["protocols"]["field"]["deployed"]["rows"]] for label, evs in groups.items()}
    sensors = {e["protocols"]["field"]["deployed"]["sensors"] for evs in groups.values() for e in evs
               if "deployed" in e["protocols"].get("field", {})}
    header = ["row", "level (mean height)"]
    for label in groups:
        header += [f"{label} success", f"{label} survival", f"{label} speed / cmd", f"{label} falls"]
        if deployed[label]:
            header.append(f"{label} success deployed ({', '.join(sorted(sensors))} sensors)")
    lines = []
    terrain = _names(groups, "terrain")
    for name in terrain:
        per = _rows(groups, name)
        any_row = next(r for rows in per.values() for r in rows)
        cells = [name, _level_label(any_row)]
        for label, rows in per.items():
            cells += [_cell([r["success"] for r in rows], 3), _cell([r["survival"] for r in rows], 3),
                      _cell([r["score"] for r in rows], 2), _falls(rows)]
            if deployed[label]:
                cells.append(_cell([r["success"] for r in deployed[label] if r["name"] == name], 3))
        lines.append(cells)
    if terrain:
        parts.append(_table(f"Terrain: walk {first['distance']:g} m at {first['speed']:g} m/s within "
                            f"{first['terrain_seconds']:g} s (success: got there without a fall)", header, lines))
    header = ["row", "vx [m/s]", "wz [rad/s]"]
    for label in groups:
        header += [f"{label} survival", f"{label} yaw-rate error [rad/s]", f"{label} within 0.1"]
    lines = []
    for name in _names(groups, "yaw"):
        per = _rows(groups, name)
        any_row = next(r for rows in per.values() for r in rows)
        cells = [name, f"{any_row['vx']:g}", f"{any_row['wz']:+g}"]
        for rows in per.values():
            cells += [_cell([r["survival"] for r in rows], 3), _cell([r["score"] for r in rows], 3),
                      _cell([r["success"] for r in rows], 3)]
        lines.append(cells)
    if lines:
        parts.append(_table("Turning: mean |yaw rate - command| after 1 s", header, lines))
    parts.append(_tracking_table(groups, "lateral", "Sideways: mean |v_lateral - command| after 1 s (success: "
                                 "survived, within 0.08 m/s)"))
    parts.append(_tracking_table(groups, "forward", "Forward and back beyond the walk test: mean |vx - command| "
                                 "after 1 s, the command limited to each robot's reach (success: within 0.1 m/s)"))
    parts.append(_tracking_table(groups, "gait", "Gaits: the contact schedule matched after 1 s (success: survived, "
                                 "matched >= 0.85, tracking within 0.1 m/s); robots beyond their reach at a gait "
                                 "are not commanded it; feet down mid-swing: the share of each swing's middle half "
                                 "with the foot on the ground", ("feet_down_mid_swing", "feet down mid-swing")))
    parts.append(_tracking_table(groups, "gait_switch", "Gait switches while walking at 0.3 m/s, every ordered "
                                 "pair of moving gaits (success: survived)"))
    if _names(groups, "stand"):
        parts.append(_stand_table(groups))
    if _names(groups, "sequence"):
        parts.append(_sequence_table(groups))
    return "\n".join(parts)


def _stand_table(groups: Groups) -> str:
    header = ["group", "survival", "drift [m]", "foot lift-offs / episode", "feet lifted [share]",
              "base height error [m]", "success"]
    lines = []
    for label, rows in _rows(groups, "stand").items():
        lines.append([label, _cell([r["survival"] for r in rows], 3), _cell([r["score"] for r in rows], 3),
                      _cell([r["lift_offs"] for r in rows], 1), _cell([r["lifted_share"] for r in rows], 3),
                      _cell([r["height_error"] for r in rows], 4), _cell([r["success"] for r in rows], 3)])
    return _table("Standing: 2 s walking, then 10 s at a zero command, measured after 1 s (success: no lift-off, "
                  "drift <= 2 cm, height within 1 cm)", header, lines)


def _sequence_table(groups: Groups) -> str:
    header = ["segment from [s]", "command (vx, wz)"]
    for label in groups:
        header += [f"{label} vx error [m/s]", f"{label} wz error [rad/s]", f"{label} settled",
                   f"{label} settle time [s]"]
    lines = []
    per = _rows(groups, "sequence")
    for k, seg in enumerate(next(r for rows in per.values() for r in rows)["segments"]):
        cells = [f"{seg['t']:g}", f"({seg['vx']:g}, {seg['wz']:g})"]
        for rows in per.values():
            segs = [r["segments"][k] for r in rows]
            cells += [_cell([s["vx_error"] for s in segs], 3), _cell([s["wz_error"] for s in segs], 3),
                      _cell([s.get("settled") for s in segs], 3), _cell([s.get("settle_s") for s in segs], 2)]
        lines.append(cells)
    survival = "; ".join(f"{label}: survival {_cell([r['survival'] for r in rows], 3)}, all settled within 1 s "
                         f"{_cell([r['success'] for r in rows], 3)}" for label, rows in per.items())
    return _table("Command sequence: stand, walk, turn while walking, walk back, stand (errors after 1 s of each "
                  "segment)", header, lines) + f"\n{survival}.\n"


def _tracking_table(groups: Groups, group: str, title: str, figure: tuple[str, str] | None = None) -> str:
    """A row per task of ``group``: each label's survival, score and success (the row's note where unsupported),
    and ``figure`` (a row key and its column's name) where given."""
    names = _names(groups, group)
    if not names:
        return ""
    header = ["row"]
    for label in groups:
        header += [f"{label} survival", f"{label} score", f"{label} success"]
        header += [f"{label} {figure[1]}"] if figure else []
    lines, score_names = [], set()
    for name in names:
        cells = [name]
        for rows in _rows(groups, name).values():
            live = [r for r in rows if r["supported"]]
            if not live:
                cells += [rows[0].get("note", "-") if rows else "-", "-", "-"] + (["-"] if figure else [])
                continue
            score_names |= {r["score_name"] for r in live}
            extra = [r["beyond_reach"] for r in live if r.get("beyond_reach")]
            cells += [_cell([r["survival"] for r in live], 3), _cell([r["score"] for r in live], 3),
                      _cell([r["success"] for r in live], 3) + (f" ({extra[0]} beyond reach)" if extra else "")]
            cells += [_cell([r.get(figure[0]) for r in live], 3)] if figure else []
        lines.append(cells)
    return _table(title, header, lines) + (f"\nscore: {'; '.join(sorted(score_names))}.\n" if score_names else "")


def plot_field_terrain(groups: Groups, path: Path) -> bool:
    """Success against terrain level, one panel per kind, a line per group."""
    kinds = [k for k in KINDS if k != "flat"]
    if not any(r.get("kind") in kinds for evs in groups.values() for e in evs
               for r in e["protocols"].get("field", {}).get("rows", ())):
        return False
    from metaloco.evaluation.report import _figure, _save

    plt = _figure()
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5), squeeze=False)
    for ax, kind in zip(axes.ravel(), kinds):
        for label, evs in groups.items():
            rows = [[r for r in e["protocols"]["field"]["rows"] if r.get("kind") == kind]
                    for e in evs if "field" in e["protocols"]]
            if not rows:
                continue
            levels = [r["level"] for r in rows[0]]
            success = np.mean([[r["success"] for r in seed] for seed in rows], axis=0)
            ax.plot(levels, success, "o-", label=label)
        ax.set_title(kind.replace("_", " "))
        ax.set_xlabel("slope [deg]" if kind in SLOPE_KINDS else "height [fraction of h0]")
        ax.set_ylabel("success")
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Field test: success against terrain level")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return True


def field_fallen_table(table: dict) -> str:
    """The test robots that fell in the field rows (``field.fallen_robots``), most falls first, with the rows they
    fell in and their support ratios; "" when none fell or the evaluation predates the list."""
    fallen = table.get("fallen_robots")
    if not fallen:
        return ""
    lines = [[r["robot"], r["template"], r["layout"], f"{r['height_over_half_wheelbase']:.2f}",
              f"{r['height_over_half_track']:.2f}", f"{r['falls']} / {r['episodes']}",
              ", ".join(name + (f" x{n}" if n > 1 else "") for name, n in r["rows"].items())] for r in fallen]
    return _table("Field test: the robots that fell (support ratios: stance height over half the wheelbase and over "
                  "half the track)", ["robot", "template", "leg layout", "h0 / half wheelbase", "h0 / half track",
                                      "falls / episodes", "rows fallen in"], lines)


def field_proportions_table(table: dict) -> str:
    """The gait, gait-switch and stand rows over every test robot and over those proportioned like real robots
    (``real_proportions``), where a row has both; "" where none has (or the evaluation predates the split)."""
    rows = [r for r in table["rows"] if "real_proportions" in r]
    if not rows:
        return ""
    wheelbase, track = real_proportions()

    def figures(row: dict) -> list[str]:
        if not row["supported"]:
            return [str(row["episodes"]), "-", "-", "-"]
        return [str(row["episodes"]), _cell([row["survival"]], 3), _cell([row.get("score")], 3),
                _cell([row["success"]], 3)]

    lines = [[r["name"], (r["score_name"] or "-").replace("|", "\\|"), *figures(r), *figures(r["real_proportions"])]
             for r in rows]
    robots = rows[0]["real_proportions"]["robots"]
    return _table(f"Field test on the {robots} test robots proportioned like real ones (stance height at most "
                  f"{wheelbase:.2f} times half the wheelbase and {track:.2f} times half the track, the templates' "
                  "largest)", ["row", "score", "all: episodes", "all: survival", "all: score", "all: success",
                              "real proportions: episodes", "real proportions: survival", "real proportions: score",
                              "real proportions: success"], lines)


def plot_gait_falls(table: dict, path: Path) -> bool:
    """Each gait's falls against the robots' support ratios: a panel per gait, every test robot a dot at its stance
    height over half the wheelbase (a bound stands on a front or hind pair) and over half the track (a pace on one
    side), the ones that fell in the gait's rows in red, sized by their falls. False (no plot) without gait rows
    or robot proportions."""
    proportions = table.get("proportions")
    rows = [r for r in table["rows"] if r["group"] == "gait" and r["supported"]]
    if not proportions or not rows or "fallen_robots" not in table:
        return False
    from metaloco.evaluation.report import _figure, _save

    gaits = list(dict.fromkeys(r["gait"] for r in rows))
    names = list(proportions)
    xy = np.array([proportions[n] for n in names])
    wheelbase, track = real_proportions()
    lower_left = np.minimum(xy.min(0), (wheelbase, track)) - 0.1
    plt = _figure()
    fig, axes = plt.subplots(1, len(gaits), figsize=(3.2 * len(gaits), 3.4), squeeze=False, sharex=True, sharey=True)
    for ax, gait in zip(axes[0], gaits):
        mine = [r["name"] for r in rows if r["gait"] == gait]
        falls = {f["robot"]: sum(n for row, n in f["rows"].items() if row in mine) for f in table["fallen_robots"]}
        count = np.array([falls.get(n, 0) for n in names])
        ax.scatter(xy[count == 0, 0], xy[count == 0, 1], s=14, c="tab:green", alpha=0.6)
        ax.scatter(xy[count > 0, 0], xy[count > 0, 1], s=18 + 18 * count[count > 0], c="tab:red", alpha=0.7)
        episodes = sum(r["episodes"] for r in rows if r["gait"] == gait)
        ax.set_title(f"{gait}: {int(count.sum())} falls / {episodes} episodes", fontsize=10)
        ax.set_xlabel("h0 / half wheelbase")
        ax.grid(alpha=0.3)
        ax.plot([lower_left[0], wheelbase, wheelbase], [track, track, lower_left[1]], "k--", lw=0.8)
    axes[0][0].set_ylabel("h0 / half track")
    for colour, size, label in (("tab:green", 14, "no fall"), ("tab:red", 36, "fell (size: falls)")):
        axes[0][0].scatter([], [], s=size, c=colour, label=label)  # the legend's markers, whatever the first panel has
    axes[0][0].plot([], [], "k--", lw=0.8, label="real robots' largest")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Field test: where each gait falls, by the robots' proportions")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return True


def field_summary_lines(table: dict) -> list[str]:
    """``eval``'s terminal lines for the field test: one per task group."""
    rows = table["rows"]

    def line(group: str, fmt) -> str:
        return f"{'':>6}  {group:<8} " + " | ".join(fmt(r) for r in rows if r["group"] == group)

    def tracked(prefix: int):
        return lambda r: (f"{r['name'][prefix:]} " + (f"ok {r['success']:.2f}" if r["supported"] else "n/a"))

    groups = {r["group"] for r in rows}
    lines = [" field" + ("  success by terrain (got 4 m without a fall):" if "terrain" in groups else "")]
    if "terrain" in groups:
        lines.append(line("terrain", lambda r: f"{r['name'][8:]} {r['success']:.2f}"))
    if "deployed" in table:
        lines.append(f"{'':>6}  deployed ({table['deployed']['sensors']} sensors) "
                     + " | ".join(f"{r['name'][8:]} {r['success']:.2f}" for r in table["deployed"]["rows"]))
    formats = {"yaw": lambda r: f"{r['name'][4:]} err {r['score']:.2f}", "lateral": tracked(8), "forward": tracked(8),
               "gait": tracked(5),
               "gait_switch": lambda r: f"surv {r['survival']:.2f}" if r["supported"] else "n/a"}
    lines += [line(group, fmt) for group, fmt in formats.items() if group in groups]
    for r in rows:
        if r["group"] == "stand":
            lines.append(f"{'':>6}  stand    surv {r['survival']:.2f}, drift {r['score']:.3f} m, "
                         f"{r['lift_offs']:.1f} lift-offs, height error {r['height_error']:.4f} m")
        elif r["group"] == "sequence":
            lines.append(f"{'':>6}  sequence surv {r['survival']:.2f}, every change settled within 1 s: "
                         f"{r['success']:.2f}")
    return lines
