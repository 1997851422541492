#!/usr/bin/python3
"""The calibration report as a person sees it: a simulated session is solved and reported by
the real `accelcal`, the HTML is loaded by headless Chromium at a phone and a desktop width, and
the test checks that the page loaded without console messages, is self-contained (no script, no
external file), that every figure is present and non-empty in the rendered DOM and the
screenshot, and that the numbers shown equal those in the calibration JSON.

Usage: test_report_browser.py PATH/TO/accelcal    (exit 77: skipped, chromium or matplotlib
missing; tools/install-deps.sh installs both)
       test_report_browser.py --bad-input PATH/TO/accelcal   (clear errors, nothing left behind)
       test_report_browser.py --gyro DATA_DIR PATH/TO/accelcal  (the xsens recording solved with
           its gyro: the gyroscope section's figure and numbers; exit 77 where DATA_DIR/xsens is
           absent, as in a user's clone)
       test_report_browser.py --temperature PATH/TO/accelcal  (a warming session: the
           temperature figure and the offset drift shown against the JSON)
"""

import html.parser
import json
import os
import shutil
import subprocess
import sys
import tempfile

SKIP = 77
WIDTHS = {"phone": (390, 3000), "desktop": (1280, 3000)}


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def run(argv, **kwargs):
    p = subprocess.run(argv, capture_output=True, text=True, timeout=300, **kwargs)
    return p


class ReportDom(html.parser.HTMLParser):
    """What the test reads back from Chromium's DOM: figures (and how much each draws), the
    marked numbers, the cells of the hold table, anything that would load from outside."""

    def __init__(self):
        super().__init__()
        self.figures = {}        # data-figure -> number of drawing elements inside
        self.viewboxes = {}
        self.values = {}         # data-value -> text
        self.residuals = {}      # hold index -> text of its residual cell
        self.pair_residuals = {}  # gyro turn index -> text of its calibrated-angle cell
        self.external = []       # script, link, img, iframe, url(...) references
        self._figure = None
        self._depth = 0
        self._value = None
        self._hold = None
        self._residual = False
        self._pair = None
        self._pair_residual = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag in ("script", "link", "iframe", "img", "object", "embed"):
            self.external.append(f"<{tag} {a}>")
        if tag == "svg" and "data-figure" in a and self._figure is None:
            self._figure = a["data-figure"]
            self.figures[self._figure] = 0
            self.viewboxes[self._figure] = a.get("viewbox") or a.get("viewBox") or ""
            self._depth = 0
        elif self._figure is not None:
            if tag == "svg":
                self._depth += 1
            if tag in ("path", "image", "use", "rect", "polyline", "text"):
                self.figures[self._figure] += 1
            href = a.get("xlink:href") or a.get("href") or ""
            if href and not href.startswith(("#", "data:")):
                self.external.append(f"{self._figure}: href {href[:60]}")
        if "data-value" in a:
            self._value = a["data-value"]
            self.values[self._value] = ""
        if tag == "tr" and "data-hold" in a:
            self._hold = int(a["data-hold"])
        if tag == "td" and "residual" in (a.get("class") or "").split():
            self._residual = True
            self.residuals[self._hold] = ""
        if tag == "tr" and "data-pair" in a:
            self._pair = int(a["data-pair"])
        if tag == "td" and "pair-residual" in (a.get("class") or "").split():
            self._pair_residual = True
            self.pair_residuals[self._pair] = ""

    def handle_endtag(self, tag):
        if tag == "svg" and self._figure is not None:
            if self._depth == 0:
                self._figure = None
            else:
                self._depth -= 1
        if tag in ("div", "b", "span"):
            self._value = None
        if tag == "td":
            self._residual = False
            self._pair_residual = False
        if tag == "tr":
            self._hold = None
            self._pair = None

    def handle_data(self, data):
        if self._value is not None:
            self.values[self._value] += data
        if self._residual:
            self.residuals[self._hold] += data
        if self._pair_residual:
            self.pair_residuals[self._pair] += data


def chromium_binary():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def chromium(binary, url, profile, extra):
    return run([binary, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                "--no-first-run", "--disable-extensions", f"--user-data-dir={profile}",
                "--enable-logging=stderr", "--v=0", *extra, url])


def rendered_dom(browser, report, profile, size):
    """The report's DOM as Chromium rendered it at `size` (width, height); fails on a console
    message or when the page did not load."""
    width, height = size
    p = chromium(browser, "file://" + report.replace(" ", "%20"), profile,
                 [f"--window-size={width},{height}", "--dump-dom"])
    if p.returncode != 0 or "</html>" not in p.stdout:
        fail(f"--dump-dom failed: {p.stderr[-2000:]}")
    console = [line for line in p.stderr.splitlines() if ":CONSOLE" in line]
    if console:
        fail("console messages while loading:\n" + "\n".join(console))
    dom = ReportDom()
    dom.feed(p.stdout)
    return dom


def check_cells(shown, wanted, what):
    """The table cells `shown` (row number from 1 -> text) are exactly `wanted`, in order."""
    if len(shown) != len(wanted):
        fail(f"{what}: {len(shown)} rows shown, the calibration has {len(wanted)}")
    for i, want in enumerate(wanted, start=1):
        if shown.get(i, "").strip() != want:
            fail(f"{what} {i}: shown {shown.get(i)!r}, JSON says {want}")


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{path}: not a PNG")
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def distinct_colours(path):
    """How many colours the screenshot has (a blank or failed page has one or two)."""
    try:
        from PIL import Image  # python3-pil comes with python3-matplotlib
    except ImportError:
        return None
    with Image.open(path) as im:
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
    return len(colours) if colours else 1 << 20


def simulate_and_solve(accelcal, tmp, units="g"):
    rec = os.path.join(tmp, f"session-{units}.csv")
    cal_path = os.path.join(tmp, f"cal-{units}.json")
    with open(rec, "w") as out:
        p = subprocess.run([accelcal, "simulate", "--seed", "7", "--poses", "12", "--hand-held",
                            "--units", units], stdout=out, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        fail(f"simulate: {p.stderr}")
    p = run([accelcal, "solve", rec, "-o", cal_path, "-q"])
    if p.returncode != 0:
        fail(f"solve: exit {p.returncode}: {p.stderr}")
    return rec, cal_path


def expect_refused(accelcal, args, code, words, output, env=None):
    p = run([accelcal, "report", *args], env=env)
    if p.returncode != code:
        fail(f"report {args}: exit {p.returncode}, expected {code}: {p.stderr}")
    for w in words:
        if w not in p.stderr:
            fail(f"report {args}: the message does not say {w!r}: {p.stderr}")
    print(f"refused as expected: {p.stderr.strip()}")


def bad_input(accelcal):
    """Bad input gets a clear error and leaves nothing behind (no partial or temporary file)."""
    with tempfile.TemporaryDirectory(prefix="accelcal report ") as tmp:
        rec, cal_path = simulate_and_solve(accelcal, tmp)
        out_dir = os.path.join(tmp, "out")
        os.mkdir(out_dir)
        out = os.path.join(out_dir, "report.html")

        with open(cal_path) as f:
            cal = json.load(f)
        cal["orientations"] = []
        bare = os.path.join(tmp, "bare.json")
        with open(bare, "w") as f:
            json.dump(cal, f)
        expect_refused(accelcal, [bare, "-o", out], 2, [bare, "field orientations", "no orientations"],
                       out)

        counts_rec, _ = simulate_and_solve(accelcal, tmp, "counts")
        expect_refused(accelcal, [cal_path, "--recording", counts_rec, "-o", out], 2,
                       [counts_rec, "counts", "calibration corrects readings in g"], out)
        # Without its '# units:' comment the mismatch is seen in the magnitudes.
        unlabelled = os.path.join(tmp, "unlabelled.csv")
        with open(counts_rec) as src, open(unlabelled, "w") as dst:
            dst.writelines(line for line in src if not line.startswith("#"))
        expect_refused(accelcal, [cal_path, "--recording", unlabelled, "-o", out], 2,
                       [unlabelled, "does not match the calibration"], out)

        not_a_dir = os.path.join(tmp, "file.txt")
        open(not_a_dir, "w").close()
        expect_refused(accelcal, [cal_path, "-o", os.path.join(not_a_dir, "r.html")], 1,
                       ["is not a directory"], None)
        expect_refused(accelcal, [cal_path, "-o", os.path.join(tmp, "no", "r.html")], 1,
                       ["does not exist"], None)
        expect_refused(accelcal, [cal_path, "-o", out_dir], 1, ["is a directory"], None)
        if os.listdir(out_dir):
            fail(f"refused reports left files behind: {os.listdir(out_dir)}")

        # A renderer that fails half-way (output written, then a crash) leaves the old report.
        with open(out, "w") as f:
            f.write("the previous report")
        broken = os.path.join(tmp, "broken_renderer.py")
        with open(broken, "w") as f:
            f.write("import sys\nopen(sys.argv[2], 'w').write('<html>half')\n"
                    "sys.exit('renderer crashed')\n")
        env = dict(os.environ, ACCELCAL_REPORT_RENDERER=broken)
        expect_refused(accelcal, [cal_path, "-o", out], 1, ["renderer failed"], out, env=env)
        with open(out) as f:
            if f.read() != "the previous report":
                fail("a failed render replaced the previous report")
        if os.listdir(out_dir) != ["report.html"]:
            fail(f"a failed render left files behind: {os.listdir(out_dir)}")
    print("ok")
    return 0


def gyro_report(data_dir, accelcal):
    """The xsens recording solved with its gyro (the tool finds its own holds), reported: the
    gyroscope section is drawn, and its numbers are those of the calibration JSON."""
    xsens = os.path.join(data_dir, "xsens")
    if not os.path.exists(os.path.join(xsens, "xsens_gyro.mat")):
        print(f"SKIP: {xsens} is absent (the shared reference data are not beside this clone)")
        return SKIP
    browser = chromium_binary()
    if browser is None:
        print("SKIP: no chromium (tools/install-deps.sh installs it)")
        return SKIP
    with tempfile.TemporaryDirectory(prefix="accelcal report ") as tmp:
        cal_path = os.path.join(tmp, "xsens gyro.json")
        p = run([accelcal, "solve", "-q", "--units", "raw", "--gravity", "9.81744", "--gyro",
                 os.path.join(xsens, "xsens_gyro.mat"), "--gyro-units", "raw",
                 os.path.join(xsens, "xsens_acc.mat"), "-o", cal_path])
        if p.returncode != 0:
            fail(f"solve with the gyro: exit {p.returncode}: {p.stderr}")
        report = os.path.join(tmp, "report.html")
        p = run([accelcal, "report", cal_path, "-o", report])
        if p.returncode != 0:
            fail(f"report: exit {p.returncode}: {p.stderr}")
        with open(cal_path) as f:
            gyro = json.load(f)["gyro"]
        dom = rendered_dom(browser, report, os.path.join(tmp, "profile"), WIDTHS["desktop"])
        if dom.figures.get("gyro-pairs", 0) < 20:
            fail(f"the gyro-pairs figure is missing or empty: {dom.figures}")
        for key in ("residual_rms_deg", "uncalibrated_rms_deg"):
            shown = dom.values.get(f"gyro_{key}", "").split()
            want = f'{gyro["quality"][key]:.3f}'
            if not shown or shown[0] != want:
                fail(f"gyro {key} shown {shown}, calibration JSON says {want}")
        pairs = gyro["pairs"]
        check_cells(dom.pair_residuals, [f'{p["residual_deg"]:.3f}' for p in pairs], "turn")
        print(f"gyro: {len(pairs)} turns, {gyro['quality']['residual_rms_deg']:.3f} deg rms "
              "shown as in the JSON")
    print("ok")
    return 0


def temperature_report(accelcal):
    """A session whose chip drifts with temperature (datasheet tempco, a 20-45 C ramp), solved
    with temperature terms and reported: the temperature figure is drawn and the offset drift
    shown is M c (mg per C) computed here from the calibration JSON."""
    browser = chromium_binary()
    if browser is None:
        print("SKIP: no chromium (tools/install-deps.sh installs it)")
        return SKIP
    with tempfile.TemporaryDirectory(prefix="accelcal report ") as tmp:
        rec = os.path.join(tmp, "warming.csv")
        cal_path = os.path.join(tmp, "warming.json")
        p = run([accelcal, "simulate", "--seed", "4", "--poses", "12", "--hand-held", "--tempco",
                 "datasheet", "--temp-profile", "ramp", "--temp-start", "20", "--temp-end", "45",
                 "--temp-ramp", "300", "-o", rec])
        if p.returncode != 0:
            fail(f"simulate: {p.stderr}")
        p = run([accelcal, "solve", rec, "-o", cal_path, "-q"])
        if p.returncode != 0:
            fail(f"solve: exit {p.returncode}: {p.stderr}")
        with open(cal_path) as f:
            cal = json.load(f)
        if "temperature" not in cal:
            fail("the solve made no temperature terms: the test needs them")
        report = os.path.join(tmp, "report.html")
        p = run([accelcal, "report", cal_path, "--recording", rec, "-o", report])
        if p.returncode != 0:
            fail(f"report: exit {p.returncode}: {p.stderr}")
        dom = rendered_dom(browser, report, os.path.join(tmp, "profile"), WIDTHS["desktop"])
        for figure in ("temperature-model", "recording-1"):
            if dom.figures.get(figure, 0) < 20:
                fail(f"the {figure} figure is missing or empty: {dom.figures}")
        m, c, g = cal["matrix"], cal["temperature"]["bias_per_c"], cal["gravity_mps2"]
        want = [1000.0 / g * sum(m[i][j] * c[j] for j in range(3)) for i in range(3)]
        shown = dom.values.get("temperature_drift_mg_per_c", "").split()[:3]
        try:
            got = [float(v) for v in shown]
        except ValueError:
            got = []
        if len(got) != 3 or any(abs(a - b) > 6e-4 for a, b in zip(got, want)):
            fail(f"offset drift shown {shown}, M c from the JSON is {want}")
        print(f"temperature: drift {shown} mg/C as in the JSON")
    print("ok")
    return 0


def main(argv):
    if len(argv) == 3 and argv[1] == "--bad-input":
        return bad_input(argv[2])
    if len(argv) == 4 and argv[1] == "--gyro":
        return gyro_report(argv[2], argv[3])
    if len(argv) == 3 and argv[1] == "--temperature":
        return temperature_report(argv[2])
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    accelcal = argv[1]
    browser = chromium_binary()
    if browser is None:
        print("SKIP: no chromium (tools/install-deps.sh installs it)")
        return SKIP
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        print("SKIP: no python3-matplotlib (tools/install-deps.sh installs it)")
        return SKIP

    with tempfile.TemporaryDirectory(prefix="accelcal report ") as tmp:  # a path with a space
        rec, cal_path = simulate_and_solve(accelcal, tmp)
        report = os.path.join(tmp, "report.html")
        p = run([accelcal, "report", cal_path, "--recording", rec, "--history", cal_path,
                 "-o", report])
        if p.returncode != 0:
            fail(f"report: exit {p.returncode}: {p.stderr}")
        with open(cal_path) as f:
            cal = json.load(f)

        url = "file://" + report.replace(" ", "%20")
        for name, (width, height) in WIDTHS.items():
            profile = os.path.join(tmp, f"profile-{name}")
            shot = os.path.join(tmp, f"{name}.png")
            p = chromium(browser, url, profile,
                         [f"--window-size={width},{height}", f"--screenshot={shot}"])
            console = [line for line in p.stderr.splitlines() if ":CONSOLE" in line]
            if console:
                fail(f"{name}: console messages while loading:\n" + "\n".join(console))
            if not os.path.exists(shot):
                fail(f"{name}: no screenshot: {p.stderr[-2000:]}")
            if png_size(shot) != (width, height):
                fail(f"{name}: screenshot is {png_size(shot)}, asked {width}x{height}")
            colours = distinct_colours(shot)
            if colours is not None and colours < 50:
                fail(f"{name}: the screenshot has {colours} colours: a blank page?")
            print(f"{name}: {width}x{height} screenshot, {colours} colours, no console message")

            check_dom(rendered_dom(browser, report, profile, (width, height)), cal, name)
    print("ok")
    return 0


def check_dom(dom, cal, name):
    if dom.external:
        fail(f"{name}: the report is not self-contained: {dom.external[:5]}")
    expected = {"orientations", "error-map", "residuals", "recording-1", "history"}
    missing = expected - set(dom.figures)
    if missing:
        fail(f"{name}: figures missing from the page: {sorted(missing)} (have "
             f"{sorted(dom.figures)})")
    for figure, drawn in dom.figures.items():
        box = [float(v) for v in dom.viewboxes[figure].replace(",", " ").split()] or [0, 0, 0, 0]
        if drawn < 20 or len(box) != 4 or box[2] <= 0 or box[3] <= 0:
            fail(f"{name}: figure {figure} is empty ({drawn} elements, viewBox {box})")
    shown = dom.values.get("predicted_rms_error_mg", "").split()
    predicted = f'{cal["quality"]["predicted_rms_error_mg"]:.3f}'
    if not shown or shown[0] != predicted:
        fail(f"{name}: predicted error shown {shown}, calibration JSON says {predicted}")
    shown_map = dom.values.get("error_map_rms_mg", "").strip()
    if shown_map != predicted:
        fail(f"{name}: the error map's RMS shows {shown_map}, calibration JSON says {predicted}")
    orientations = cal["orientations"]
    check_cells(dom.residuals, [f'{o["residual_mg"]:+.3f}' for o in orientations],
                f"{name}: hold residual")
    print(f"{name}: {len(dom.figures)} figures, predicted {predicted} mg and "
          f"{len(orientations)} residuals as in the JSON")


if __name__ == "__main__":
    sys.exit(main(sys.argv))
