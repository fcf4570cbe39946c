"""style.py — shared look of the chemopost figures: fonts, the class markers of
the paper's state diagrams, coating colours, time-axis scaling.

Class markers (Moradi et al. 2024, Sec. III B and Figs. 2, 7): the paper names
three of them in its text — "stable behavior (grey boxes)", "highly damped
oscillations (green triangles)", "oscillatory behavior (red stars)". It does
not name the markers of the damped and unstable classes; ours are an orange
circle (damped) and a black cross (unstable), chosen to stay distinct from the
three named ones and from the coating colours.

Coating colours follow Fig. 8: "The red post is coated with urease and the
blue post is coated with CAT enzyme ... The passive posts are colored green,
with tips shown in magenta."
"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

CLASSES = ["stable", "damped", "highly damped", "oscillatory", "unstable"]

CLASS_STYLE = {
    "stable": dict(marker="s", color="0.55", ms=9, label="stable"),
    "damped": dict(marker="o", color="tab:orange", ms=9, label="damped"),
    "highly damped": dict(marker="^", color="tab:green", ms=10, label="highly damped"),
    "oscillatory": dict(marker="*", color="tab:red", ms=15, label="oscillatory"),
    "unstable": dict(marker="X", color="black", ms=9, label="unstable"),
}

PASSIVE_COLOR = "tab:green"
TIP_COLOR = "magenta"


def normalise_class(label):
    """'Highly_Damped', 'highly-damped', 'highly damped' -> 'highly damped';
    'oscillating' -> 'oscillatory'; unknown -> None."""
    s = " ".join(str(label).strip().lower().replace("_", " ").replace("-", " ").split())
    aliases = {"oscillating": "oscillatory", "oscillation": "oscillatory",
               "highly damped oscillation": "highly damped", "stationary": "stable"}
    s = aliases.get(s, s)
    return s if s in CLASS_STYLE else None


def coating_color(coating):
    """Colour of a post with this coating: CAT blue, UR (urease) red, another
    enzyme purple, passive green."""
    c = (coating or "none").strip().lower()
    if c in ("", "none", "passive"):
        return PASSIVE_COLOR
    if c.startswith("ur"):
        return "tab:red"
    if c.startswith("cat"):
        return "tab:blue"
    return "tab:purple"


def setup():
    """Readable defaults for every figure."""
    plt.rcParams.update({
        "font.size": 11,
        "axes.labelsize": 11,
        "axes.titlesize": 12,
        "legend.fontsize": 9.5,
        "xtick.labelsize": 10,
        "ytick.labelsize": 10,
        "figure.dpi": 110,
        "savefig.dpi": 130,
        "axes.grid": False,
        "lines.linewidth": 1.4,
    })


def time_scale(t_max):
    """(factor, unit) to show times up to t_max seconds: s, min or h."""
    if t_max >= 3 * 3600:
        return 1.0 / 3600.0, "h"
    if t_max >= 5 * 60:
        return 1.0 / 60.0, "min"
    return 1.0, "s"


def save(fig, path):
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path
