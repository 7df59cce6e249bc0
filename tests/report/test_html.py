"""The markdown subset the report uses, to one self-contained HTML page."""

from __future__ import annotations

import base64

from studies.report.html import markdown_to_html, render_page, slug

PNG = b"\x89PNG\r\n\x1a\nfake"


def test_headings_get_anchors_that_the_contents_links_use():
    html = markdown_to_html(
        "## 3. Baseline: the paper's case\n\n- [3. Baseline: the paper's "
        "case](#3-baseline-the-paper-s-case)"
    )
    assert '<h2 id="3-baseline-the-paper-s-case">' in html
    assert 'href="#3-baseline-the-paper-s-case"' in html
    assert slug("1. Findings") == "1-findings"


def test_text_is_escaped_before_markup():
    html = markdown_to_html("FST->MRT <b>x</b> & `a<b` **bold** *it*")
    assert "FST-&gt;MRT &lt;b&gt;x&lt;/b&gt; &amp; <code>a&lt;b</code>" in html
    assert "<strong>bold</strong> <em>it</em>" in html


def test_tables_align_numbers_right():
    html = markdown_to_html("| a | b |\n|---|---:|\n| x | 1.5 |\n| y | ∞ |")
    assert '<th>a</th><th class="num">b</th>' in html
    assert '<td>x</td><td class="num">1.5</td>' in html
    assert html.count("<tr>") == 3


def test_images_are_embedded_as_base64_png():
    html = markdown_to_html(
        "![Fig. 7: F (kN)](figures/f7.png)", image={"figures/f7.png": PNG}.__getitem__
    )
    assert f'src="data:image/png;base64,{base64.b64encode(PNG).decode()}"' in html
    assert "<figcaption>Fig. 7: F (kN)</figcaption>" in html
    assert "figures/f7.png" not in html


def test_notes_lists_code_blocks():
    text = "> **Cannot show** maps: no surrogate\n\n- one\n- two\n\n```toml\n[study]\nx = 1\n```"
    html = markdown_to_html(text)
    assert "<blockquote><p><strong>Cannot show</strong> maps: no surrogate</p></blockquote>" in html
    assert "<ul><li>one</li><li>two</li></ul>" in html
    assert "<pre><code>[study]\nx = 1</code></pre>" in html


def test_page_is_a_complete_document_without_scripts_or_network():
    page = render_page("R", "<p>x</p>")
    assert page.startswith("<!DOCTYPE html>") and "<style>" in page
    assert "<script" not in page and "http" not in page
