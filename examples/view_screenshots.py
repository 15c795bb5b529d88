"""The screenshots of docs/view.md: the flagship's page in headless Chromium (Debian's
`chromium`, through Playwright), its top level, a tooltip, a subsystem and a plot, and a study's page.

    .venv/bin/python examples/view_screenshots.py     # writes docs/images/view_*.png
"""

import os
import sys
import tempfile

import blocksim

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "blocksim"))
from view_browser import Page, launch  # noqa: E402

IMAGES = os.path.join(ROOT, "docs", "images")


def main():
    folder = tempfile.mkdtemp(prefix="blocksim-view-")
    hat = os.path.join(ROOT, "diagrams", "hat.yaml")
    npz = os.path.join(folder, "hat.npz")
    blocksim.simulate(blocksim.load(hat), t_final=20.0).save(npz)
    page_file = blocksim.view(hat, result=npz, path=os.path.join(folder, "hat.html"))
    pw, browser = launch()
    try:
        page = Page(browser, "file://" + page_file)
        page.page.screenshot(path=os.path.join(IMAGES, "view_hat.png"))
        page.page.hover('[data-block="accommodation"] rect')
        page.page.screenshot(path=os.path.join(IMAGES, "view_tooltip.png"))
        page.js("window.blocksimView.open('hydraulics/j2')")
        page.page.mouse.move(0, 0)
        page.page.screenshot(path=os.path.join(IMAGES, "view_subsystem.png"))
        page.js("window.blocksimView.open('')")
        page.js("window.blocksimView.plot('human.force')")
        page.page.screenshot(path=os.path.join(IMAGES, "view_plot.png"))
        page.close()
        msd = os.path.join(ROOT, "diagrams", "msd.yaml")
        study = os.path.join(folder, "study")
        blocksim.sweep(msd, grid={"k": [2.0, 4.0, 8.0], "c": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]},
                       metrics={"x_max": "max(x.out)"}, t_final=20.0, scheduler="synchronous",
                       out=study, keep_traces=True, progress=False)
        page = Page(browser, "file://" + blocksim.view(msd, study=study,
                                                       path=os.path.join(folder, "st.html")))
        page.page.screenshot(path=os.path.join(IMAGES, "view_study.png"))
        page.close()
    finally:
        browser.close()
        pw.stop()
    print("wrote", ", ".join(f"docs/images/view_{n}.png"
                             for n in ("hat", "tooltip", "subsystem", "plot", "study")))


if __name__ == "__main__":
    main()
