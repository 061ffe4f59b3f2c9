import base64
import html
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt

from puu_pin.report import html as report


def test_table_escapes_and_formats():
    text = report.table_html(["name", "value"], [["<b>", 1.23456789], ["n", 3]], number_format="{:.3f}")
    assert "&lt;b&gt;" in text and "<b>" not in text
    assert '<td class="num">1.235</td>' in text and '<td class="num">3</td>' in text


def test_a_png_is_embedded_byte_for_byte_with_its_caption(tmp_path):
    fig, ax = plt.subplots(figsize=(2, 1))
    ax.plot([0, 1], [0, 1])
    png = tmp_path / "f.png"
    fig.savefig(png, dpi=50, bbox_inches="tight")
    plt.close(fig)
    text = report.image_html(png.read_bytes(), "a <caption>")
    data = re.search(r'src="data:image/png;base64,([^"]+)"', text).group(1)
    assert base64.b64decode(data) == png.read_bytes()
    image = mpimg.imread(png)[..., :3]
    height, width = image.shape[:2]
    assert 30 < height < width < 160  # a 2 x 1 inch figure at 50 dpi, trimmed to its content
    assert (image.min(axis=-1) < 0.5).mean() > 0.005  # the line and the axes are drawn
    assert "<figcaption>a &lt;caption&gt;</figcaption>" in text


def test_scene_iframe_round_trips_the_page():
    page = '<!DOCTYPE html><html><body><script>var a = "x" < 1 && true;</script></body></html>'
    text = report.scene_html(page)
    srcdoc = re.search(r'srcdoc="([^"]*)"', text).group(1)
    assert html.unescape(srcdoc) == page


def test_render_marks_failed_sections_and_lists_files(tmp_path):
    sections = [
        report.Section("Good", "<p>fine</p>", [tmp_path / "a.csv"]),
        report.Section("Bad", "", error="ValueError: broken <here>"),
    ]
    path = report.write(tmp_path / "report.html", "T", sections)
    text = path.read_text()
    assert '<section id="s0"><h2>Good</h2>' in text and "<code>a.csv</code>" in text
    assert "This section failed: ValueError: broken &lt;here&gt;" in text
    assert not re.search(r'(src|href)="https?://', text), "the report must be self-contained"
