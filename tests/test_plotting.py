import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from devrl.book.page import figure_markdown  # noqa: E402
from devrl.book.plotting import (  # noqa: E402
    SMALLEST_TEXT_KEY,
    alt_text,
    band_plot,
    figure_data,
    legend_below,
    legend_under,
    save_figure,
    smallest_text_px,
    stack_plot,
)


def _figure():
    fig, (left, right) = plt.subplots(1, 2)
    # Three seeds: medians 2, 4 and quartiles by hand (numpy's linear rule).
    band_plot(left, np.array([10, 20]), np.array([[1.0, 3.0], [2.0, 4.0], [4.0, 8.0]]), "A")
    left.axhline(0.5)  # a reference line: not data
    left.set(xlabel="steps", ylabel="success", title="with tutor")
    right.scatter([1.0, 2.0], [0.25, 0.75], s=[30, 60])
    return fig


def test_figure_data_lists_each_plotted_point_with_its_band():
    data = figure_data(_figure())
    curve = data[data.series == "A"]
    assert curve.panel.tolist() == ["with tutor"] * 2 and curve.x.tolist() == [10, 20]
    assert curve.y.tolist() == [2.0, 4.0]
    assert curve.band_low.tolist() == [1.5, 3.5] and curve.band_high.tolist() == [3.0, 6.0]
    points = data[data.panel == "panel 2"]
    assert points[["x", "y", "marker_size"]].values.tolist() == [[1, 0.25, 30], [2, 0.75, 60]]
    assert len(data) == 4  # the reference line is left out


def test_a_stacked_layer_is_listed_with_its_own_values_not_the_stacked_sums():
    fig, ax = plt.subplots()
    stack_plot(ax, [1, 2], np.array([[0.25, 0.5], [0.75, 0.5]]), ["A", "B"])
    data = figure_data(fig)
    assert data[data.series == "B"].y.tolist() == [0.75, 0.5]
    assert alt_text(fig, "Figure 9.8").endswith("A ends at 0.5 (x = 2); B ends at 0.5 (x = 2).")


def test_alt_text_says_what_is_plotted_and_where_it_ends():
    assert alt_text(_figure(), "Figure 9.9") == (
        "Figure 9.9. with tutor: success against steps; A ends at 4 (x = 20). "
        "panel 2: 2 points, y from 0.25 to 0.75.")


def test_saved_csv_reads_back_as_the_plotted_data(tmp_path):
    paths = save_figure(_figure(), tmp_path, 9, 9)
    assert [p.name for p in paths] == ["fig9_9.png", "fig9_9.svg", "fig9_9.csv"]
    saved = pd.read_csv(paths[2])
    assert saved.y.tolist() == [2.0, 4.0, 0.25, 0.75]
    assert saved.band_high.tolist()[:2] == [3.0, 6.0]


def test_figure_markdown_shows_the_bitmap_with_its_alt_text_and_its_downloads():
    text = figure_markdown("Thesis caption.", [f"../figures/f.{x}" for x in ("png", "svg", "csv")],
                           'A "quoted" text', "results/gaze/paper/")
    assert text.startswith("Thesis caption.\n\n```{image} ../figures/f.png\n")
    assert 'alt: "A \\"quoted\\" text"' in text and "class: devrl-figure" in text
    assert "{download}`Vector figure (SVG) <../figures/f.svg>`" in text
    assert "{download}`Plotted data (CSV) <../figures/f.csv>`" in text


def test_the_smallest_text_is_measured_in_the_saved_bitmaps_pixels_and_recorded_in_it(tmp_path):
    from PIL import Image

    fig = _figure()
    with matplotlib.rc_context({"savefig.dpi": 150}):
        fig.text(0.5, 0.5, "tiny", fontsize=6)
        fig.text(0.5, 0.2, "", fontsize=2)  # no text: not shown, not counted
        assert smallest_text_px(fig) == 6 * 150 / 72  # 12.5 px
        png = save_figure(fig, tmp_path, 9, 9)[0]
    assert Image.open(png).text[SMALLEST_TEXT_KEY] == "12.5"
    markdown = figure_markdown(None, ["f.png", "f.svg", "f.csv"], "alt", "runs/", 12.5)
    assert "class: devrl-figure devrl-smallest-125\n" in markdown


def test_a_figures_legend_lies_under_its_panels_each_label_once():
    fig, (left, right) = plt.subplots(1, 2)
    for ax in (left, right):
        ax.plot([0, 1], [0, 1], label="A")
        ax.plot([0, 1], [1, 0], label="B" if ax is left else "C")
        ax.legend()
    legend_below(fig)
    assert left.get_legend() is None and right.get_legend() is None
    (legend,) = fig.legends
    assert [t.get_text() for t in legend.get_texts()] == ["A", "B", "C"]
    fig.canvas.draw()  # a legend is placed when drawn
    renderer = fig.canvas.get_renderer()
    lowest = min(ax.get_tightbbox(renderer).y0 for ax in (left, right))  # x labels included
    assert legend.get_window_extent(renderer).y1 <= lowest


def test_a_panels_own_legend_lies_under_its_x_label():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], label="A")
    ax.set_xlabel("steps")
    legend_under(ax)
    fig.canvas.draw()  # a legend is placed when drawn
    renderer = fig.canvas.get_renderer()
    label = ax.xaxis.label.get_window_extent(renderer)
    assert ax.get_legend().get_window_extent(renderer).y1 <= label.y0
