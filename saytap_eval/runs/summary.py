"""Scores and summary of a run (pandas): accuracy per command and interface, overall accuracy with a
95% interval clustered by command, and the noanswer rate shown apart from accuracy.

The paper's 25 basic commands (comparable with its Figure 5) and the 5 extended ones are
summarised apart. Trials that failed in the tool (status=error) are counted, not scored.
"""

from __future__ import annotations

import math

import pandas as pd

from saytap_eval.language.commands import get_command
from saytap_eval.runs.feasibility import reference_summary
from saytap_eval.runs.prices import load_prices  # noqa: F401  (its home until issue 23; tests import it here)

Z95 = 1.959964


def clustered_interval(df: pd.DataFrame) -> tuple[float, float, float]:
    """Mean of ``correct`` and its 95% interval with a cluster-robust SE (clusters: commands)."""
    if df.empty:
        return (math.nan, math.nan, math.nan)
    y = df["correct"].astype(float)
    p = float(y.mean())
    clusters = df.assign(r=y - p).groupby("command")["r"].sum()
    C, N = len(clusters), len(df)
    if C < 2:
        return (p, math.nan, math.nan)
    se = math.sqrt(C / (C - 1) * float((clusters ** 2).sum())) / N
    return (p, max(0.0, p - Z95 * se), min(1.0, p + Z95 * se))


def scores_frame(records: list[dict]) -> pd.DataFrame:
    """One row per scored trial."""
    rows = []
    for r in records:
        rows.append({"interface": r["interface"], "command": r["command"], "trial": r["trial"],
                     "kind": get_command(r["command"]).kind, "status": r["status"], "verdict": r.get("verdict"),
                     "correct": r.get("verdict") == "correct", "noanswer": r.get("verdict") == "noanswer",
                     "truncated": r.get("finish_reason") == "length",  # the answer hit max_tokens
                     **_language_columns(r), **sim_columns(r.get("sim")), "template_key": template_key(r),
                     "reference_verdict": (r.get("reference") or {}).get("realized_verdict"),
                     "feasibility": r.get("feasibility")})
    return pd.DataFrame(rows, columns=COLUMNS)


def template_key(r: dict) -> str:
    """The distinct (command, velocity, template) a trial asked the robot for (issue 21); every
    answer to a command that gave no template is the same non-answer."""
    rows = r.get("template")
    if not rows:
        return f"{r['command']}|no template"
    return f"{r['command']}|{r.get('velocity')}|{' '.join(rows)}"


SIM_COLUMNS = ["sim_status", "fell", "contact_agreement", "contact_FL", "contact_FR", "contact_RL", "contact_RR",
               "mean_vx", "vx_error"]
REALIZED_COLUMNS = ["realized_verdict", "realized_reason", "realized_template", "realized_velocity", "realized_mean_vx"]
SIM_COLUMNS += REALIZED_COLUMNS  # what the robot did, judged by the command's checker (saytap_eval/language/realized.py)
# chance-corrected contact metrics, falls and drift (saytap_eval/sim/metrics.py; issue 8)
METRIC_COLUMNS = ["chance_agreement", "best_constant_agreement", "contact_kappa", "stance_recall", "swing_recall", "fall_time_s",
                  "heading_drift_deg", "lateral_drift_m", "dynamics",
                  "declined"]  # the envelope's cell a controller stood on instead (sim/controllers/envelope.py)
SIM_COLUMNS += METRIC_COLUMNS
# tokens, model, answer form and whether the request carried a JSON schema (issue 12)
LANGUAGE_COLUMNS = ["model", "input_tokens", "output_tokens", "structured", "answer_format"]
COLUMNS = ["interface", "command", "trial", "kind", "status", "verdict", "correct", "noanswer", "truncated"] \
    + LANGUAGE_COLUMNS \
    + SIM_COLUMNS \
    + ["template_key"] \
    + ["reference_verdict", "feasibility"]  # the reference controller's walk of an accepted template (issue 19)


def sim_columns(sim: dict | None) -> dict:
    if not sim:
        return {}
    per = sim["contact_agreement_per_foot"]
    return {"sim_status": sim["status"], "fell": sim["fell"], "contact_agreement": sim["contact_agreement"],
            **{f"contact_{f}": per[f] for f in ("FL", "FR", "RL", "RR")}, "mean_vx": sim["mean_vx"],
            "vx_error": sim["vx_error"], **{k: sim.get(k) for k in REALIZED_COLUMNS + METRIC_COLUMNS},
            "realized_template": " ".join(sim["realized_template"]) if sim.get("realized_template") else None}


def closed_loop(df: pd.DataFrame) -> dict | None:
    """Closed-loop figures over accepted (correct) trials and over every executed trial.

    Agreement comes with its chance levels (an all-feet-down controller on the same templates, and the
    best constant contact per foot, issue 21), Cohen's
    kappa (mean over trials where it is defined: not on stands) and the stance/swing recalls.
    """
    ran = df[df["sim_status"].notna()]
    if ran.empty:
        return None

    def mean(d: pd.DataFrame, col: str, absolute: bool = False) -> float | None:
        if col not in d or not len(d):
            return None
        x = pd.to_numeric(d[col], errors="coerce")
        return _num(float((x.abs() if absolute else x).mean()))

    def stats(d: pd.DataFrame) -> dict:
        return {"executed": int(len(d)), "contact_agreement": mean(d, "contact_agreement"),
                "chance_agreement": mean(d, "chance_agreement"),
                "best_constant_agreement": mean(d, "best_constant_agreement"),  # issue 21: best constant per foot
                "contact_kappa": mean(d, "contact_kappa"),
                "stance_recall": mean(d, "stance_recall"), "swing_recall": mean(d, "swing_recall"),
                "vx_error": mean(d, "vx_error"), "abs_heading_drift_deg": mean(d, "heading_drift_deg", True),
                "abs_lateral_drift_m": mean(d, "lateral_drift_m", True),
                "falls": int(d["fell"].astype(bool).sum()),
                # stood on by the controller's envelope: neither realized nor fallen
                "declined": int(d["declined"].notna().sum()) if "declined" in d else 0}

    return {"accepted": stats(ran[ran["correct"]]), "all": stats(ran)}


def per_command(df: pd.DataFrame) -> pd.DataFrame:
    ok = df[df["status"] == "ok"]
    g = ok.groupby(["interface", "command", "kind"])
    # all_correct / any_correct: the command's share in pass^k and pass@k (issue 12)
    return g.agg(trials=("correct", "size"), accuracy=("correct", "mean"), noanswer_rate=("noanswer", "mean"),
                 all_correct=("correct", "all"), any_correct=("correct", "any")).reset_index()


def summarize(df: pd.DataFrame) -> dict:
    """The summary.json body: per interface, per kind (basic/extended), per command."""
    out: dict = {"interfaces": {}}
    for iface, d in df.groupby("interface", sort=False):
        scored = d[d["status"] == "ok"]
        entry: dict = {"trials": int(len(d)), "errors": int((d["status"] != "ok").sum()),
                       "truncated": int(scored["truncated"].astype(bool).sum())}
        for kind in ("basic", "extended"):
            k = scored[scored["kind"] == kind]
            acc, lo, hi = clustered_interval(k)
            entry[kind] = {"trials": int(len(k)), "accuracy": _num(acc), "ci95": [_num(lo), _num(hi)],
                           "noanswer_rate": _num(float(k["noanswer"].mean()) if len(k) else math.nan)}
        entry["per_command"] = {
            str(int(c)): {"accuracy": _num(float(g["correct"].mean())), "noanswer_rate": _num(float(g["noanswer"].mean())),
                          "trials": int(len(g))}
            for c, g in scored.groupby("command")}
        cl = closed_loop(scored)
        if cl is not None:
            entry["closed_loop"] = cl
            for kind in ("basic", "extended"):
                entry[kind].update(realized_accuracy(scored[scored["kind"] == kind]))
            for c, g in scored.groupby("command"):
                sub = closed_loop(g)
                real = realized_accuracy(g)
                entry["per_command"][str(int(c))]["realized_accuracy"] = real["realized_accuracy"]
                entry["per_command"][str(int(c))]["realized_accuracy_distinct"] = real["realized_accuracy_distinct"]
                if sub is not None:
                    entry["per_command"][str(int(c))]["closed_loop"] = sub["all"]
        ref = reference_summary(scored, clustered_interval)
        if ref is not None:
            entry["reference"] = ref
        add_language_metrics(entry, scored, d)
        out["interfaces"][iface] = entry
    out["tokens"] = _tokens(df)
    return out


def realized_accuracy(df: pd.DataFrame) -> dict:
    """Share of trials whose realized motion passes the command's checker, with the same clustered interval.

    A trial that did not parse (never executed) or fell counts as a failure (saytap_eval/language/realized.py).
    """
    acc, lo, hi = clustered_interval(df.assign(correct=df["realized_verdict"] == "correct"))
    return {"realized_accuracy": _num(acc), "realized_ci95": [_num(lo), _num(hi)], **realized_distinct(df)}


def realized_distinct(df: pd.DataFrame) -> dict:
    """Realized accuracy per distinct (command, velocity, template) beside the per-trial figure (issue 21).

    A model often repeats one template in all five trials, and identical templates give identical
    rollouts, so the per-trial figure counts one rollout five times. Here each distinct template of a
    command weighs one: its share of trials realized correct (0 or 1 when its rollouts agree), averaged
    over the distinct templates. ``distinct_templates`` counts them.
    """
    if df.empty or "template_key" not in df:
        return {"realized_accuracy_distinct": None, "distinct_templates": 0}
    per = (df["realized_verdict"] == "correct").groupby(df["template_key"]).mean()
    return {"realized_accuracy_distinct": _num(float(per.mean())), "distinct_templates": int(len(per))}


def _num(x: float) -> float | None:
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else round(float(x), 4)


def format_table(summary: dict) -> str:
    """The summary as a plain-text table for the terminal."""
    lines = [f"{'interface':<10} {'basic acc':>9} {'95% CI':>15} {'realized':>8} {'95% CI':>15} {'distinct':>8} {'noanswer':>8} "
             f"{'extended':>8} {'ext real':>8} {'errors':>6} {'sim contact':>11} {'vx err':>6} {'falls':>7}"]
    for iface, e in summary["interfaces"].items():
        b, x = e["basic"], e["extended"]
        fmt = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
        span = lambda c: "-" if not c or c[0] is None else f"[{c[0]:.3f}, {c[1]:.3f}]"  # noqa: E731
        ci, real = span(b["ci95"]), (f"{fmt(b.get('realized_accuracy')):>8} {span(b.get('realized_ci95')):>15} "
                                     f"{fmt(b.get('realized_accuracy_distinct')):>8}")
        lines.append(f"{iface:<10} {fmt(b['accuracy']):>9} {ci:>15} {real} {fmt(b['noanswer_rate']):>8} "
                     f"{fmt(x['accuracy']):>8} {fmt(x.get('realized_accuracy')):>8} {e['errors']:>6}"
                     + _closed_loop_cells(e.get("closed_loop")))
    return "\n".join(lines)


def _closed_loop_cells(cl: dict | None) -> str:
    if not cl:
        return f" {'-':>11} {'-':>6} {'-':>7}"
    a = cl["all"]
    fmt = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
    declined = f" ({a['declined']} declined)" if a.get("declined") else ""  # stood on by the envelope
    return f" {fmt(a['contact_agreement']):>11} {fmt(a['vx_error']):>6} {str(a['falls']) + '/' + str(a['executed']):>7}{declined}"


# --- issue 12: pass^k / pass@k, tokens, answer forms, cost, paired comparison -------------------


def _language_columns(r: dict) -> dict:
    usage = r.get("usage") or {}
    model = r.get("model_id") or str(r.get("model", "")).partition("/")[2] or r.get("model")
    return {"model": model, "input_tokens": usage.get("prompt_tokens"), "output_tokens": usage.get("completion_tokens"),
            "structured": bool(r.get("structured", False)), "answer_format": r.get("answer_format")}


def pass_k(df: pd.DataFrame) -> dict:
    """pass^k and pass@k over the commands of ``df`` (scored trials).

    k is the largest number of scored trials of any command; a command with fewer scored trials
    (some failed in the tool) is left out and counted in ``commands_short``. ``pass_all_k`` is the
    share of commands whose k trials are all correct (pass^k, consistency over repeats),
    ``pass_any_k`` the share with at least one correct trial (pass@k).
    """
    if df.empty:
        return {"k": 0, "pass_all_k": None, "pass_any_k": None, "commands": 0, "commands_short": 0}
    g = df.groupby("command")["correct"]
    n = g.size()
    k = int(n.max())
    full = n[n == k].index
    allc = g.all()[full]
    anyc = g.any()[full]
    return {"k": k, "pass_all_k": _num(float(allc.mean())), "pass_any_k": _num(float(anyc.mean())),
            "commands": int(len(full)), "commands_short": int(len(n) - len(full))}


def _tokens(df: pd.DataFrame) -> dict:
    """Input (prompt) and output (completion) tokens the provider reported, summed; None when none did."""
    def total(col: str) -> int | None:
        x = pd.to_numeric(df[col], errors="coerce") if col in df else pd.Series(dtype=float)
        return int(x.sum()) if x.notna().any() else None
    return {"input": total("input_tokens"), "output": total("output_tokens")}


def add_language_metrics(entry: dict, scored: pd.DataFrame, d: pd.DataFrame) -> None:
    """pass^k per kind, tokens per interface and command, answer forms and noanswer with and without
    a schema in the request (``run --structured``)."""
    for kind in ("basic", "extended"):
        entry[kind].update(pass_k(scored[scored["kind"] == kind]))
    entry["tokens"] = _tokens(d)
    for c, g in d.groupby("command"):
        if str(int(c)) in entry["per_command"]:
            entry["per_command"][str(int(c))]["tokens"] = _tokens(g)
    forms = scored["answer_format"].fillna("unknown").value_counts()
    entry["answer_formats"] = {str(f): int(n) for f, n in forms.items()}
    structured = scored["structured"].astype(bool)
    entry["noanswer_rate_structured"] = _num(float(scored[structured]["noanswer"].mean())) if structured.any() else None
    entry["noanswer_rate_free"] = _num(float(scored[~structured]["noanswer"].mean())) if (~structured).any() else None


def costs(df: pd.DataFrame, prices: dict[str, dict[str, float]]) -> dict:
    """USD cost per interface and in total from reported tokens; models missing from ``prices``
    are named in ``unpriced`` (their tokens are not costed) rather than guessed."""
    per: dict = {}
    unpriced: set[str] = set()
    total = 0.0
    for iface, d in df.groupby("interface", sort=False):
        usd = 0.0
        for model, g in d.groupby(d["model"].fillna("?")):
            price = prices.get(str(model))
            if price is None:
                unpriced.add(str(model))
                continue
            tin = pd.to_numeric(g["input_tokens"], errors="coerce").fillna(0).sum()
            tout = pd.to_numeric(g["output_tokens"], errors="coerce").fillna(0).sum()
            usd += tin / 1e6 * price["input"] + tout / 1e6 * price["output"]
        per[iface] = round(usd, 6)
        total += usd
    return {"usd": round(total, 6), "per_interface": per, "unpriced_models": sorted(unpriced)}


def mcnemar_exact(b: int, c: int) -> float:
    """Two-sided exact McNemar p-value: the binomial test of b discordant pairs against c, p = 1/2.

    p = min(1, 2 * P[X <= min(b, c)]) with X ~ Binomial(b + c, 1/2); 1.0 when there is no discordant pair.
    """
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def command_correct(df: pd.DataFrame) -> pd.Series:
    """Per (interface, command): correct when more than half of its scored trials are correct."""
    g = df[df["status"] == "ok"].groupby(["interface", "command"])["correct"]
    return g.mean() > 0.5


def paired_comparison(df_a: pd.DataFrame, df_b: pd.DataFrame) -> dict:
    """Run A against run B, per interface present in both, paired by command.

    A command counts as correct in a run when the majority of its trials are (more than half);
    the four cells (both, only A, only B, neither) and McNemar's exact test on the discordant
    cells (only A vs only B) say whether the two runs differ beyond chance.
    """
    a, b = command_correct(df_a), command_correct(df_b)
    out = {}
    for iface in dict.fromkeys(list(a.index.get_level_values(0)) + list(b.index.get_level_values(0))):
        if iface not in a.index.get_level_values(0) or iface not in b.index.get_level_values(0):
            continue
        sa, sb = a[iface], b[iface]
        common = sorted(set(sa.index) & set(sb.index))
        if not common:
            continue
        pa, pb = sa[common].astype(bool), sb[common].astype(bool)
        cells = {"both": int((pa & pb).sum()), "only_a": int((pa & ~pb).sum()),
                 "only_b": int((~pa & pb).sum()), "neither": int((~pa & ~pb).sum())}
        out[iface] = dict(cells, commands=len(common), only_a_ids=[int(c) for c in common if pa[c] and not pb[c]],
                          only_b_ids=[int(c) for c in common if pb[c] and not pa[c]],
                          mcnemar_p=round(mcnemar_exact(cells["only_a"], cells["only_b"]), 6))
    return out


def report_tables(runs: list[tuple[str, list[dict], dict]], prices: dict | None = None) -> dict:
    """What the report shows of issue 12's metrics, from (label, records, summary) per run.

    Returns ``language``: one row per run and interface (pass^k and pass@k per kind, noanswer with
    and without a schema, answer forms, tokens, cost when ``prices`` is given), and ``paired``:
    the per-command comparison of the first two runs (None unless exactly two runs are given).
    """
    rows = []
    frames = []
    for label, records, summary in runs:
        df = scores_frame(records)
        frames.append(df)
        cost = costs(df, prices) if prices is not None else None
        for iface, e in summary.get("interfaces", {}).items():
            b, x = e.get("basic", {}), e.get("extended", {})
            rows.append({"run": label, "interface": iface, "k": b.get("k"),
                         "pass_all_basic": b.get("pass_all_k"), "pass_any_basic": b.get("pass_any_k"),
                         "pass_all_extended": x.get("pass_all_k"), "pass_any_extended": x.get("pass_any_k"),
                         "noanswer_free": e.get("noanswer_rate_free"), "noanswer_structured": e.get("noanswer_rate_structured"),
                         "answer_formats": ", ".join(f"{k} {v}" for k, v in (e.get("answer_formats") or {}).items()),
                         "input_tokens": (e.get("tokens") or {}).get("input"),
                         "output_tokens": (e.get("tokens") or {}).get("output"),
                         "cost_usd": None if cost is None else cost["per_interface"].get(iface),
                         "unpriced": "" if cost is None else ", ".join(cost["unpriced_models"])})
    paired = None
    if len(runs) == 2:
        cmp = paired_comparison(*frames)
        paired = {"a": runs[0][0], "b": runs[1][0],
                  "rows": [dict(v, interface=k) for k, v in cmp.items()]}
    return {"language": rows, "paired": paired, "prices_given": prices is not None}


def format_paired(paired: dict | None) -> str:
    """The paired comparison as a plain-text table for the terminal ('' without one)."""
    if not paired or not paired["rows"]:
        return ""
    lines = [f"paired by command (A = {paired['a']}, B = {paired['b']}; correct = more than half of its trials)",
             f"{'interface':<10} {'commands':>8} {'both':>5} {'only A':>6} {'only B':>6} {'neither':>7} {'McNemar p':>9}"]
    for r in paired["rows"]:
        lines.append(f"{r['interface']:<10} {r['commands']:>8} {r['both']:>5} {r['only_a']:>6} {r['only_b']:>6} "
                     f"{r['neither']:>7} {r['mcnemar_p']:>9.4f}")
    return "\n".join(lines)
