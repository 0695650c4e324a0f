"""The demo's picture: success rate, resonance and rule counts over episodes."""

from __future__ import annotations

from pathlib import Path

from service.demo.run import DemoRun

WINDOW = 5


def moving(values: list[float], window: int = WINDOW) -> list[float]:
    return [
        sum(values[max(0, i - window + 1) : i + 1]) / len(values[max(0, i - window + 1) : i + 1])
        for i in range(len(values))
    ]


def draw(run: DemoRun, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    numbers = [e.number for e in run.episodes]
    success = moving([e.held / e.attempts for e in run.episodes])
    figure, (rates, counts) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    rates.plot(
        numbers,
        success,
        color="tab:blue",
        linestyle="-",
        linewidth=2,
        label=f"placements that held ({WINDOW}-episode moving mean)",
    )
    rho = [(e.number, e.mean_rho) for e in run.episodes if e.mean_rho is not None]
    if rho:
        rates.plot(
            [n for n, _ in rho],
            [r for _, r in rho],
            color="tab:orange",
            linestyle="--",
            marker="o",
            markersize=3,
            label="resonance (mean rho of the episode)",
        )
    rates.set_ylim(-0.05, 1.05)
    rates.set_ylabel("share")
    counts.step(
        numbers,
        [e.principles for e in run.episodes],
        where="post",
        color="tab:green",
        linestyle="-",
        linewidth=2,
        label="principles (active)",
    )
    counts.step(
        numbers,
        [e.hypotheses for e in run.episodes],
        where="post",
        color="tab:purple",
        linestyle=":",
        linewidth=2,
        label="hypotheses under test",
    )
    counts.set_ylabel("rules")
    counts.set_xlabel("episode")
    counts.yaxis.set_major_locator(MaxNLocator(integer=True))
    counts.xaxis.set_major_locator(MaxNLocator(integer=True))
    for axes in (rates, counts):
        axes.axvline(
            run.change_at - 0.5, color="tab:red", linestyle="-.", label="the physics change"
        )
        axes.legend(loc="best", fontsize=8)
        axes.grid(alpha=0.3)
    rates.set_title(
        f"physmem demo: stacking, {len(numbers)} episodes, "
        f"physics change at episode {run.change_at}"
    )
    figure.tight_layout()
    figure.savefig(out, dpi=100)
    plt.close(figure)
