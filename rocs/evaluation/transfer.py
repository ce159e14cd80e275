"""Knowledge transfer between robots, evaluated (issue 16): does robot B, with a map learnt
from a few shared objects, attribute its objects to robot A's qualities as A does?

For each shared-set size (objects per class) and seed, the shared set is drawn
(:func:`rocs.knowledge.transfer.draw_shared`); the *held-out* objects are those both robots
measured outside it. On every held-out (instance, property) pair A's own ``holds`` is the
reference, and three ways for B to name A's quality are scored by their agreement with it:

* ``transfer``: B's values through the isotonic map, attributed to A's nearest centroid;
* ``no_mapping``: B's raw values attributed to A's nearest centroid;
* ``own_kb``: B's own quality, renamed to A's by a one-to-one matching of B's qualities to
  A's that maximises their overlap on the shared objects (Hungarian, on the contingency
  table of the shared instances).

The map's method is compared too (isotonic against a least-squares line), and so are the
substitution answers: one scenario per class (:func:`rocs.evaluation.substitution.scenarios`),
the available classes each represented by one held-out object B measured, answered with
A's class knowledge and B's transferred ``holds``, against A's answer with its own holds.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rocs.config import SubstitutionConfig
from rocs.core.errors import RocsError
from rocs.dataset import instance_sort_key
from rocs.evaluation.section import Figure, Page, Section, write_page
from rocs.evaluation.substitution import reasoner, scenarios
from rocs.evaluation.table import RecordTable, Table, TextTable
from rocs.knowledge.kb import KnowledgeBase
from rocs.properties import ALL
from rocs.knowledge.transfer import AUTO, ISOTONIC, LINEAR, Robot, attribute, common_instances, draw_shared, fit_mapping, load_robot
from rocs.store import Store

TRANSFER, NO_MAPPING, OWN_KB = "transfer", "no_mapping", "own_kb"
AGREEMENT_METHODS = (TRANSFER, NO_MAPPING, OWN_KB)
ALL_PROPERTIES = "all"
SIZES = (1, 2, 5)
# The setting the goals are stated for: at most two shared objects per class.
MAIN_SIZE = 2


def agreement(predicted: dict[str, dict[str, str]], reference: dict[str, dict[str, str]], instances: list[str], props: list[str]) -> dict[str, tuple[int, int]]:
    """``{property: (agreeing pairs, pairs)}`` over ``instances``: a pair is an instance the
    reference attributes in the property; a missing prediction counts as disagreeing."""
    out = {}
    for prop in props:
        pairs = [i for i in instances if prop in reference.get(i, {})]
        same = sum(predicted.get(i, {}).get(prop) == reference[i][prop] for i in pairs)
        out[prop] = (same, len(pairs))
    return out


def matched_holds(source: Robot, target: Robot, shared: list[str]) -> dict[str, dict[str, str]]:
    """B's own holds renamed to A's qualities, per property, by the one-to-one matching of
    B's qualities to A's with the largest overlap on the shared objects.

    A quality of B left unmatched (B has more qualities than A) names nothing.
    """
    from scipy.optimize import linear_sum_assignment

    out: dict[str, dict[str, str]] = {}
    for prop in source.kb.properties:
        a_labels = [q.label for q in source.kb.qualities_of(prop)]
        b_labels = [q.label for q in target.kb.qualities_of(prop)]
        if not b_labels:
            continue
        counts = np.zeros((len(b_labels), len(a_labels)), dtype=int)
        for i in shared:
            a, b = source.kb.holds.get(i, {}).get(prop), target.kb.holds.get(i, {}).get(prop)
            if a is not None and b is not None:
                counts[b_labels.index(b), a_labels.index(a)] += 1
        rows, cols = linear_sum_assignment(-counts)
        rename = {b_labels[r]: a_labels[c] for r, c in zip(rows, cols)}
        for instance, holds in target.kb.holds.items():
            if prop in holds and holds[prop] in rename:
                out.setdefault(instance, {})[prop] = rename[holds[prop]]
    return out


@dataclass(frozen=True)
class SubstitutionCase:
    """One substitution scenario answered with A's knowledge and with B's.

    Attributes:
        seed: the seed of the scenarios and of the objects drawn for them.
        missing: the missing tool (a class of A).
        available: the held-out objects on the table, one per available class.
        own: A's answer (the substitutes tied first, empty when declined).
        answers: ``{method: answer}`` for ``transfer`` and ``no_mapping``.
    """

    seed: int
    missing: str
    available: tuple[str, ...]
    own: tuple[str, ...]
    answers: dict[str, tuple[str, ...]]


@dataclass
class TransferEvaluation:
    """Agreement of B's attributions with A's, per setting, and the substitution answers.

    Attributes:
        source, target: the robots' names and store locations, ``(name, location)``.
        properties: the properties compared.
        sizes: shared objects per class of each setting.
        seeds: the shared-set draws.
        pairs: ``{(property, size, method, seed): (agreeing, pairs)}``; methods are
            ``transfer``, ``no_mapping``, ``own_kb``, and ``linear`` and ``auto`` (the map's comparisons).
        substitution: the answered scenarios at :data:`MAIN_SIZE` objects per class.
        maps_example: the isotonic and linear maps of seed ``seeds[0]`` at :data:`MAIN_SIZE`,
            with the shared points, for the figure: ``{(property, dimension): (x, y, isotonic, linear)}``.
        common: the number of instances both robots measured.
        auto_choices: how often the ``auto`` method chose each map, over dimensions, sizes and draws.
    """

    source: tuple[str, str]
    target: tuple[str, str]
    properties: list[str]
    sizes: tuple[int, ...]
    seeds: tuple[int, ...]
    pairs: dict[tuple[str, int, str, int], tuple[int, int]] = field(default_factory=dict)
    substitution: list[SubstitutionCase] = field(default_factory=list)
    maps_example: dict = field(default_factory=dict)
    common: int = 0
    auto_choices: dict[str, int] = field(default_factory=dict)

    def share(self, prop: str, size: int, method: str, seed: int) -> float:
        """Agreement of one setting and seed; ``all`` is the mean over the properties."""
        if prop == ALL_PROPERTIES:
            return float(np.mean([self.share(p, size, method, seed) for p in self.properties]))
        same, total = self.pairs[(prop, size, method, seed)]
        return same / total if total else float("nan")

    def mean(self, prop: str, size: int, method: str) -> float:
        """Agreement of one setting, the mean over the seeds."""
        return float(np.nanmean([self.share(prop, size, method, s) for s in self.seeds]))

    def substitution_equal(self, method: str = TRANSFER) -> tuple[int, int]:
        """(scenarios where ``method`` gives A's answer, scenarios)."""
        return sum(c.answers[method] == c.own for c in self.substitution), len(self.substitution)


def evaluate_transfer(source: Robot, target: Robot, *, sizes=SIZES, seeds=range(5), substitution: SubstitutionConfig | None = None,
                      choices: int = 5) -> TransferEvaluation:
    """Score B's attributions against A's over held-out objects, for each size and seed.

    Raises:
        RocsError: when the robots measured no instance in common, or a setting leaves no
            held-out object.
    """
    common = common_instances(source, target)
    # The paper's ten: the pinned ``all`` row is their mean (absolute extensions are mapped
    # by a transfer too, but not scored here).
    props = [p for p in source.kb.properties if p in target.tables and p in ALL]
    result = TransferEvaluation((source.name, source.location), (target.name, target.location), props, tuple(sizes), tuple(seeds), common=len(common))
    no_mapping = attribute(source, target, None)
    substitute = reasoner()
    for size in sizes:
        for seed in seeds:
            shared = draw_shared(source, target, size, seed)
            held_out = [i for i in common if i not in set(shared)]
            if not held_out:
                raise RocsError(f"{size} shared object(s) per class leave no held-out object both robots measured ({len(common)} in common)")
            iso = fit_mapping(source, target, shared, ISOTONIC)
            lin = fit_mapping(source, target, shared, LINEAR)
            auto = fit_mapping(source, target, shared, AUTO)
            predicted = {TRANSFER: attribute(source, target, iso), NO_MAPPING: no_mapping, OWN_KB: matched_holds(source, target, shared),
                         LINEAR: attribute(source, target, lin), AUTO: attribute(source, target, auto)}
            for maps in auto.maps.values():
                for m in maps:
                    result.auto_choices[m.method] = result.auto_choices.get(m.method, 0) + 1
            for method, holds in predicted.items():
                for prop, counts in agreement(holds, source.kb.holds, held_out, props).items():
                    result.pairs[(prop, size, method, seed)] = counts
            if size == MAIN_SIZE:
                if seed == result.seeds[0]:
                    result.maps_example = _maps_example(source, target, shared, iso, lin)
                result.substitution += _substitution_cases(source, predicted, held_out, seed, substitute, substitution or SubstitutionConfig(), choices)
    return result


def _maps_example(source: Robot, target: Robot, shared: list[str], iso, lin) -> dict:
    out = {}
    for prop in ("size", "flatness", "hollowness", "heaviness", "rigidity", "roughness"):
        if prop not in iso.maps:
            continue
        usable = [i for i in shared if i in source.has_value(prop) and i in target.has_value(prop)]
        x, y = target.values_of(prop, usable), source.values_of(prop, usable)
        for j, (m_iso, m_lin) in enumerate(zip(iso.maps[prop], lin.maps[prop])):
            out[(prop, m_iso.dimension)] = (x[:, j], y[:, j], m_iso, m_lin)
    return out


def _substitution_cases(source: Robot, predicted: dict, held_out: list[str], seed: int, substitute, config: SubstitutionConfig, choices: int) -> list[SubstitutionCase]:
    by_class: dict[str, list[str]] = {}
    for i in held_out:
        by_class.setdefault(source.classes[i], []).append(i)
    rng = np.random.default_rng(seed)
    kbs = {method: _kb_with_holds(source.kb, predicted[method]) for method in (TRANSFER, NO_MAPPING)}
    cases = []
    for sc in scenarios(sorted(by_class), choices, seed):
        available = tuple(sorted((by_class[c][int(rng.integers(len(by_class[c])))] for c in sc.available), key=instance_sort_key))
        own = substitute(source.kb, sc.missing, list(available), config=config)
        answers = {}
        for method, kb in kbs.items():
            answer = substitute(kb, sc.missing, list(available), config=config)
            answers[method] = answer.ties if answer.adequate else ()
        cases.append(SubstitutionCase(seed, sc.missing, available, own.ties if own.adequate else (), answers))
    return cases


def _kb_with_holds(kb: KnowledgeBase, holds: dict[str, dict[str, str]]) -> KnowledgeBase:
    """A's qualities and memberships with another robot's holds."""
    return KnowledgeBase({i: kb.instances[i] for i in holds if i in kb.instances}, kb.qualities, {i: h for i, h in holds.items() if i in kb.instances}, kb.memberships, kb.provenance)


# -- the report --------------------------------------------------------------------------


def agreement_table(result: TransferEvaluation, name: str = "transfer_agreement") -> RecordTable:
    """The pinned CSV: ``property,shared_per_class,method,agreement`` (mean over seeds)."""
    rows = []
    for prop in [*result.properties, ALL_PROPERTIES]:
        for size in result.sizes:
            for method in AGREEMENT_METHODS:
                rows.append((prop, size, method, result.mean(prop, size, method)))
    return RecordTable(name, f"Agreement with {result.source[0]}'s own qualities on held-out (instance, property) pairs, mean over {len(result.seeds)} shared-set draws",
                       ("property", "shared_per_class", "method", "agreement"), tuple(rows), {"agreement": ".3f"})


def seeds_table(result: TransferEvaluation) -> RecordTable:
    rows = []
    for (prop, size, method, seed), (same, total) in sorted(result.pairs.items(), key=lambda kv: (kv[0][1], kv[0][2], kv[0][3], kv[0][0])):
        rows.append((prop, size, method, seed, same, total, same / total if total else float("nan")))
    return RecordTable("transfer_agreement_seeds", "Every setting and shared-set draw: agreeing pairs of held-out pairs", ("property", "shared_per_class", "method", "seed", "agreeing", "pairs", "agreement"),
                       tuple(rows), {"agreement": ".3f"})


def by_property_table(result: TransferEvaluation, name: str = "transfer_by_property") -> Table:
    columns = tuple(f"{m} {s}/class" for s in result.sizes for m in AGREEMENT_METHODS)
    values = [[result.mean(p, s, m) for s in result.sizes for m in AGREEMENT_METHODS] for p in [*result.properties, ALL_PROPERTIES]]
    return Table(name, "Agreement per property (rows) and setting (method, shared objects per class), mean over the draws", "property",
                 (*result.properties, ALL_PROPERTIES), columns, np.array(values), digits=3)


def methods_table(result: TransferEvaluation, name: str = "transfer_map_methods") -> Table:
    columns = tuple(f"{m} {s}/class" for s in result.sizes for m in ("isotonic", "linear", "auto"))
    values = [[result.mean(p, s, m) for s in result.sizes for m in (TRANSFER, LINEAR, AUTO)] for p in [*result.properties, ALL_PROPERTIES]]
    return Table(name, "Agreement with the isotonic map (the transfer), a least-squares line, and the leave-one-out choice among identity, line and isotonic map", "property",
                 (*result.properties, ALL_PROPERTIES), columns, np.array(values), digits=3)


def substitution_table(result: TransferEvaluation) -> TextTable:
    def shown(answer: tuple[str, ...]) -> str:
        return ", ".join(answer) if answer else "none adequate"

    rows = tuple((str(c.seed), c.missing, ", ".join(c.available), shown(c.own), shown(c.answers[TRANSFER]), str(c.answers[TRANSFER] == c.own),
                  shown(c.answers[NO_MAPPING]), str(c.answers[NO_MAPPING] == c.own)) for c in result.substitution)
    return TextTable("transfer_substitution", f"Substitution: {result.source[0]}'s answer with its own holds, and with {result.target[0]}'s transferred holds and with its unmapped ones",
                     ("seed", "missing", "available", "own", "transfer", "transfer_equal", "no_mapping", "no_mapping_equal"), rows)


def _agreement_figure(result: TransferEvaluation, path: Path) -> Path:
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(5.6, 3.6))
    ax = fig.subplots()
    for method, marker in zip(AGREEMENT_METHODS, "osd"):
        per_seed = np.array([[result.share(ALL_PROPERTIES, s, method, seed) for seed in result.seeds] for s in result.sizes])
        ax.errorbar(result.sizes, per_seed.mean(axis=1), yerr=[per_seed.mean(axis=1) - per_seed.min(axis=1), per_seed.max(axis=1) - per_seed.mean(axis=1)],
                    marker=marker, capsize=3, label=method)
    ax.axhline(0.9, color="#888888", linestyle=":", linewidth=1)
    ax.set_xticks(result.sizes)
    ax.set_xlabel("shared objects per class")
    ax.set_ylabel("agreement (mean over properties)")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(f"{result.target[0]} in {result.source[0]}'s terms (bars: min-max over draws)", fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight", metadata={"Software": None})
    return path


def _maps_figure(result: TransferEvaluation, path: Path) -> Path:
    from matplotlib.figure import Figure as MplFigure

    panels = list(result.maps_example.items())
    ncols = 4
    nrows = -(-len(panels) // ncols)
    fig = MplFigure(figsize=(3.2 * ncols, 2.8 * nrows))
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax, ((prop, dim), (x, y, iso, lin)) in zip(axes, panels):
        ax.scatter(x, y, s=12, color="black", zorder=3, label="shared objects")
        lo, hi = float(min(x.min(), y.min())), float(max(x.max(), y.max()))
        grid = np.linspace(lo - 0.1 * (hi - lo + 1e-9), hi + 0.1 * (hi - lo + 1e-9), 200)
        ax.plot(grid, iso.apply(grid), label="isotonic")
        ax.plot(grid, lin.apply(grid), linestyle="--", label="linear")
        ax.set_title(f"{prop} {dim}" if prop != dim and dim != prop.removesuffix("ness") else prop, fontsize=9)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    axes[0].legend(fontsize=7)
    fig.supxlabel(f"{result.target[0]}'s value", fontsize=9)
    fig.supylabel(f"{result.source[0]}'s value", fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight", metadata={"Software": None})
    return path


def transfer_sections(result: TransferEvaluation, reverse: TransferEvaluation | None, out_dir: Path) -> list[Section]:
    """The evaluation as report sections; figures are written into ``out_dir/figures``."""
    a, b = result.source[0], result.target[0]
    main = Section("agreement", f"{b}'s objects in {a}'s qualities",
                   f"Reference: {a}'s own holds. Held-out pairs: (instance, property) of the {result.common} objects both robots measured, outside the "
                   f"shared set; sizes {', '.join(map(str, result.sizes))} objects per class, {len(result.seeds)} seeded draws each.")
    for size in result.sizes:
        main.notes.append(f"{size} shared per class: transfer {result.mean(ALL_PROPERTIES, size, TRANSFER):.1%}, no mapping "
                          f"{result.mean(ALL_PROPERTIES, size, NO_MAPPING):.1%}, own KB matched {result.mean(ALL_PROPERTIES, size, OWN_KB):.1%} (mean over the properties).")
    main.tables += [agreement_table(result), by_property_table(result), seeds_table(result)]
    main.figures.append(Figure("figures/transfer_agreement.png", "Agreement against shared objects per class"))
    _agreement_figure(result, out_dir / "figures" / "transfer_agreement.png")
    main.summary = {f"{m}_{s}": result.mean(ALL_PROPERTIES, s, m) for s in result.sizes for m in AGREEMENT_METHODS}

    methods = Section("map_method", "The map: isotonic against a line and a leave-one-out choice",
                      "The same shared objects, the same attribution; only the map differs: isotonic regression (monotone, piecewise linear, "
                      "clipped outside the shared range), a least-squares line, or per dimension the one of identity, line and isotonic map with "
                      "the lowest leave-one-out error on the shared objects (auto).")
    for size in result.sizes:
        methods.notes.append(f"{size} shared per class: isotonic {result.mean(ALL_PROPERTIES, size, TRANSFER):.1%}, linear {result.mean(ALL_PROPERTIES, size, LINEAR):.1%}, "
                             f"auto {result.mean(ALL_PROPERTIES, size, AUTO):.1%}.")
    total = sum(result.auto_choices.values())
    if total:
        methods.notes.append("auto chose " + ", ".join(f"{m} for {n / total:.0%}" for m, n in sorted(result.auto_choices.items())) + " of the dimensions.")
    methods.tables.append(methods_table(result))
    if result.maps_example:
        methods.figures.append(Figure("figures/transfer_maps.png", f"The maps of the first draw at {MAIN_SIZE} shared objects per class, physical dimensions"))
        _maps_figure(result, out_dir / "figures" / "transfer_maps.png")

    subst = Section("substitution", "Substitution with transferred knowledge",
                    f"One scenario per class of {a} as the missing tool, the available classes drawn as in the evaluation report, each represented by "
                    f"one held-out object; answered with {a}'s class knowledge and {b}'s holds, against {a}'s answer with its own holds "
                    f"({MAIN_SIZE} shared objects per class).")
    for seed in result.seeds:
        cases = [c for c in result.substitution if c.seed == seed]
        subst.notes.append(f"seed {seed}: transfer gives {a}'s answer in {sum(c.answers[TRANSFER] == c.own for c in cases)} of {len(cases)} scenarios, "
                           f"no mapping in {sum(c.answers[NO_MAPPING] == c.own for c in cases)}.")
    subst.tables.append(substitution_table(result))
    sections = [main, methods, subst]
    if reverse is not None:
        back = Section("reverse", f"The reverse direction: {reverse.target[0]}'s objects in {reverse.source[0]}'s qualities",
                       "The same evaluation with the robots' roles swapped.")
        for size in reverse.sizes:
            back.notes.append(f"{size} shared per class: transfer {reverse.mean(ALL_PROPERTIES, size, TRANSFER):.1%}, no mapping "
                              f"{reverse.mean(ALL_PROPERTIES, size, NO_MAPPING):.1%}, own KB matched {reverse.mean(ALL_PROPERTIES, size, OWN_KB):.1%}.")
        equal, total = reverse.substitution_equal()
        back.notes.append(f"Substitution: transfer gives {reverse.source[0]}'s answer in {equal} of {total} scenarios.")
        back.notes.append(f"{MAIN_SIZE} shared per class, the map's method: isotonic {reverse.mean(ALL_PROPERTIES, MAIN_SIZE, TRANSFER):.1%}, "
                          f"linear {reverse.mean(ALL_PROPERTIES, MAIN_SIZE, LINEAR):.1%}, auto {reverse.mean(ALL_PROPERTIES, MAIN_SIZE, AUTO):.1%}.")
        back.tables += [agreement_table(reverse, "transfer_agreement_reverse"), by_property_table(reverse, "transfer_by_property_reverse"),
                        methods_table(reverse, "transfer_map_methods_reverse")]
        sections.append(back)
    return sections


@dataclass(frozen=True)
class TransferReport:
    """What :func:`write_transfer_report` computed, and the files it wrote."""

    result: TransferEvaluation
    reverse: TransferEvaluation | None
    paths: list[Path]


def write_transfer_report(run_a: Path | str, run_b: Path | str, out_dir: Path | str, *, names: tuple[str | None, str | None] = (None, None),
                          seeds=range(5), sizes=SIZES, substitution: SubstitutionConfig | None = None, choices: int = 5, reverse: bool = True) -> TransferReport:
    """Evaluate the transfer from run B into run A's terms (and back) and write
    ``transfer.html``, ``transfer.md``, ``transfer_agreement.csv`` and the other tables.

    Raises:
        RocsError: a run without a knowledge base, runs without an instance in common, a
            setting that leaves nothing held out.
    """
    out_dir = Path(out_dir)
    with contextlib.ExitStack() as opened:
        stores = [opened.enter_context(Store(r)) for r in (run_a, run_b)]
        robots = [load_robot(s, n) for s, n in zip(stores, names)]
    result = evaluate_transfer(robots[0], robots[1], sizes=sizes, seeds=seeds, substitution=substitution, choices=choices)
    back = evaluate_transfer(robots[1], robots[0], sizes=sizes, seeds=seeds, substitution=substitution, choices=choices) if reverse else None
    lines = [f"Robot A (whose terms): `{result.source[0]}`, store `{result.source[1]}`; robot B (measured): `{result.target[0]}`, store `{result.target[1]}`.",
             f"Objects both measured: {result.common}; properties compared: {len(result.properties)}."]
    page = Page("transfer", "Knowledge transfer between robots", lines, transfer_sections(result, back, out_dir))
    paths = write_page(page, out_dir)
    return TransferReport(result, back, paths)


__all__ = ["AGREEMENT_METHODS", "ALL_PROPERTIES", "MAIN_SIZE", "NO_MAPPING", "OWN_KB", "SIZES", "TRANSFER", "SubstitutionCase", "TransferEvaluation",
           "TransferReport", "agreement", "agreement_table", "evaluate_transfer", "matched_holds", "transfer_sections", "write_transfer_report"]
