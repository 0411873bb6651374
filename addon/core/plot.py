"""The comparison as a picture (matplotlib, where it is installed): per target, the angular speed of
Blender's curve and of the rebaked one over frames with the keys marked, and the deviation between
them."""


class NoMatplotlib(ImportError):
    pass


WIDTH_IN, ROW_IN, DPI = 12.0, 2.6, 100


def write_plot(report, path, count=3):
    """Writes the worst `count` targets of a comparison report to path (PNG); returns (width, height,
    targets drawn) in pixels."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import LineCollection
    except ImportError as e:
        raise NoMatplotlib("matplotlib is not available to this Python (official Blender builds do not bundle "
                           "it): the JSON report was written, the plot was not") from e
    targets = report["targets"][:count]
    rows = max(len(targets), 1)
    fig, axes = plt.subplots(rows, 2, figsize=(WIDTH_IN, ROW_IN * rows), dpi=DPI, squeeze=False,
                             gridspec_kw={"width_ratios": [3, 2]})
    for row, t in zip(axes, targets):
        s, c = t["series"], t["compare"]
        mid = [0.5 * (a + b) for a, b in zip(s["frames"][:-1], s["frames"][1:])]
        ax = row[0]
        ax.plot(mid, s["speed_blender_deg_per_frame"], color="#d9480f", lw=1.2,
                label=f"Blender's interpolation (sharpest corner at a key {_corner(c['max_corner_blender'])})")
        ax.plot(mid, s["speed_rebaked_deg_per_frame"], color="#1864ab", lw=1.2,
                label=f"rebaked ({_corner(c['max_corner_rebaked'])})")
        # the keys' lines in one collection (a line each takes seconds on a rig keyed every frame), full
        # height whatever the speeds' scale, and left out of it and of the layout (inside the axes anyway)
        keys = LineCollection([[(k, 0), (k, 1)] for k in s["key_frames"]], colors="0.8", linewidths=0.6, zorder=0,
                              transform=ax.get_xaxis_transform())
        keys.set_in_layout(False)
        ax.add_collection(keys, autolim=False)
        for n, k in enumerate(s["long_way_segments_at"]):
            ax.axvspan(k, s["key_frames"][s["key_frames"].index(k) + 1], color="#fab005", alpha=0.5, zorder=0,
                       label="Blender turns the long way (keys of opposite sign)" if n == 0 else None)
        ax.set_title(f"{t['target']}: angular speed (keys as grey lines)", fontsize=9, loc="left")
        ax.set_ylabel("deg / frame", fontsize=8)
        ax.legend(fontsize=7, loc="upper right")
        ax.tick_params(labelsize=7)
        ax = row[1]
        ax.plot(s["frames"], s["deviation_deg"], color="#5f3dc4", lw=1.2)
        ax.set_title(f"deviation, Blender vs rebaked: max {c['max_deviation_deg']:.2f} deg at frame "
                     f"{c['frame_of_max_deviation']:g}", fontsize=9, loc="left")
        ax.set_ylabel("deg", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("frame", fontsize=8)
    # fixed margins, in inches as the rows are: tight_layout would draw the whole figure once more
    height = ROW_IN * rows
    fig.subplots_adjust(left=0.6 / WIDTH_IN, right=1 - 0.15 / WIDTH_IN, bottom=0.45 / height, top=1 - 0.3 / height,
                        wspace=0.14, hspace=0.55 / (ROW_IN - 0.55))
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return int(round(WIDTH_IN * DPI)), int(round(ROW_IN * rows * DPI)), [t["target"] for t in targets]


def _corner(x):
    return "none" if x is None else f"{x:.2f} deg/frame"
