"""The map page in a real browser: Debian's Chromium, headless, driven through its
chromedriver by Selenium, against ``sprayplan serve`` started as a user starts it.

Skipped, saying so, where Chromium or chromedriver is absent (``apt-get install chromium
chromium-driver``); under CI (``CI=true``) their absence is a failure, since ``.ci/run``
installs them. With ``SPRAYPLAN_SCREENSHOT=PATH`` the test of drawing saves the page at work
there (the README's picture: ``docs/img/map-page.png``).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import time
from pathlib import Path

import pytest
import shapely
from pymavlink import mavwp
from shapely.geometry import Polygon, shape

from sprayplan.core.sprinkler import Paraboloid, synthetic_drops
from sprayplan.vehicle.mavlink import mavlink

from . import sitl
from .webserver import serving

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
HAVE_BROWSER = Path(CHROMIUM).is_file() and Path(CHROMEDRIVER).is_file()
WHY = "Debian's chromium and chromium-driver are not installed (apt-get install chromium chromium-driver)"

if not HAVE_BROWSER and os.environ.get("CI") == "true":
    pytest.fail(f"CI must run the browser tests: {WHY}", pytrace=False)
pytestmark = [pytest.mark.browser, pytest.mark.skipif(not HAVE_BROWSER, reason=WHY)]

webdriver = pytest.importorskip("selenium.webdriver")
from selenium.webdriver.chrome.service import Service  # noqa: E402
from selenium.webdriver.common.action_chains import ActionChains  # noqa: E402
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

WAIT_S = 60


@pytest.fixture(scope="module")
def server():
    with serving("--tiles", "") as served:
        yield served.address
    assert "Traceback" not in served.stderr, served.stderr  # no request made the server fail


@pytest.fixture
def browser(server, tmp_path):
    driver = start_browser(tmp_path, server)
    wait(driver, lambda d: d.execute_script("return document.body.dataset.ready") == "true")
    yield driver
    errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE" and "/api/" not in e["message"]]
    driver.quit()
    assert not errors, errors  # no script error on the page (refused requests are the API's own)


def start_browser(tmp_path, address: str):
    """Headless Chromium on ``address``, downloading into ``tmp_path / "downloads"``."""
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in (
        "--headless=new",
        "--no-sandbox",  # root in CI's container
        "--disable-gpu",
        "--disable-dev-shm-usage",
        "--window-size=1400,860",
        "--disable-background-networking",  # the closed network refuses Chromium's own calls
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        f"--user-data-dir={tmp_path / 'profile'}",
    ):
        options.add_argument(flag)
    downloads = tmp_path / "downloads"
    downloads.mkdir(parents=True)
    options.add_experimental_option("prefs", {"download.default_directory": str(downloads)})
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.execute_cdp_cmd(
        "Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(downloads)}
    )
    driver.downloads = downloads
    driver.get(address)
    return driver


def wait(driver, condition, timeout=WAIT_S):
    return WebDriverWait(driver, timeout).until(condition)


def plans(driver) -> int:
    return int(driver.execute_script("return document.body.dataset.plans || '0'"))


def figure(driver, key: str) -> float:
    row = driver.find_element(By.CSS_SELECTOR, f'#figures tr[data-figure="{key}"] td.value')
    return float(row.text.split()[0])


def draw_field(driver, offsets) -> None:
    driver.find_element(By.CSS_SELECTOR, 'button[data-draw="field"]').click()
    area = driver.find_element(By.ID, "map")
    for dx, dy in offsets:
        ActionChains(driver).move_to_element_with_offset(area, dx, dy).click().perform()
    driver.find_element(By.ID, "finish").click()


def drawn(driver) -> dict:
    """The plan request the page would send now."""
    return json.loads(driver.execute_script("return JSON.stringify(request())"))


def drawn_polygon(driver) -> Polygon:
    (ring,) = drawn(driver)["field"]["fields"]
    return Polygon([(lon, lat) for lat, lon in ring])


def test_draw_a_field_see_its_plan_drag_a_vertex_and_see_it_change(browser):
    draw_field(browser, [(-160, -110), (160, -110), (160, 110), (-160, 110)])
    wait(browser, lambda d: plans(d) >= 1)
    first = plans(browser)
    length = figure(browser, "path_length_m")
    assert (
        figure(browser, "coverage_reachable") >= 0.999 and figure(browser, "excursion_outside_field_m") == 0
    )
    assert browser.find_elements(
        By.CSS_SELECTOR, "#map path.leaflet-interactive, #map svg path"
    )  # the path drawn
    before = drawn_polygon(browser)

    corner = browser.find_elements(By.CSS_SELECTOR, ".vertex")[2]
    ActionChains(browser).click_and_hold(corner).move_by_offset(90, 70).release().perform()
    wait(browser, lambda d: plans(d) > first and figure(d, "path_length_m") != length)
    after = drawn_polygon(browser)
    assert after.area > before.area * 1.1  # the corner went outwards: a larger field
    assert figure(browser, "path_length_m") > length
    assert figure(browser, "excursion_outside_field_m") == 0

    midpoint = browser.find_elements(By.CSS_SELECTOR, ".midpoint")[0]  # inserts a vertex
    ActionChains(browser).click_and_hold(midpoint).move_by_offset(0, -40).release().perform()
    wait(browser, lambda d: len(drawn(d)["field"]["fields"][0]) == 5)

    inserted = browser.find_elements(By.CSS_SELECTOR, ".vertex")[1]
    ActionChains(browser).context_click(inserted).perform()  # right-click deletes it again
    wait(browser, lambda d: len(drawn(d)["field"]["fields"][0]) == 4)
    ActionChains(browser).click_and_hold(
        browser.find_elements(By.CSS_SELECTOR, ".midpoint")[0]
    ).move_by_offset(0, -40).release().perform()
    wait(browser, lambda d: len(drawn(d)["field"]["fields"][0]) == 5)

    settled = plans(browser)
    browser.find_element(By.CSS_SELECTOR, 'button[data-draw="hole"]').click()
    area = browser.find_element(By.ID, "map")
    for dx, dy in [(-25, -15), (25, -15), (25, 15), (-25, 15)]:
        ActionChains(browser).move_to_element_with_offset(area, dx, dy).click().perform()
    ActionChains(browser).send_keys("\n").perform()  # Enter closes the shape
    browser.find_element(By.CSS_SELECTOR, 'button[data-point="start"]').click()
    ActionChains(browser).move_to_element_with_offset(area, -130, 90).click().perform()
    wait(browser, lambda d: plans(d) > settled and d.find_element(By.ID, "status").text.startswith("planned"))
    request = drawn(browser)
    (hole,) = request["field"]["holes"]
    obstacle = Polygon([(lon, lat) for lat, lon in hole])
    answer = browser.execute_script("return page.planned")
    paths = [
        shape(f["geometry"])
        for f in answer["layers"]["features"]
        if f["properties"]["role"] in ("spray", "transit")
    ]
    assert paths and all(
        shapely.intersection(p, obstacle.buffer(-1e-7)).length == 0 for p in paths
    )  # round it
    (start,) = [f for f in answer["layers"]["features"] if f["properties"]["role"] == "start"]
    assert (
        shapely.Point(start["geometry"]["coordinates"]).distance(shapely.Point(request["start"][::-1])) < 1e-7
    )
    assert (
        figure(browser, "excursion_outside_field_m") == 0 and figure(browser, "coverage_reachable") >= 0.999
    )
    screenshot = os.environ.get("SPRAYPLAN_SCREENSHOT")
    if screenshot:
        browser.save_screenshot(screenshot)

    slow = figure(browser, "flown_time_s")
    speed = browser.find_element(By.CSS_SELECTOR, '#settings [name="speed"]')
    speed.clear()
    speed.send_keys("4\n")
    wait(
        browser,
        lambda d: (
            d.find_element(By.ID, "status").text.startswith("planned") and figure(d, "flown_time_s") < slow
        ),
    )
    edited = drawn_polygon(browser)
    browser.refresh()  # the field and the settings persist in the page
    wait(browser, lambda d: d.execute_script("return document.body.dataset.ready") == "true")
    assert drawn_polygon(browser).equals_exact(edited, 1e-12)
    assert drawn(browser)["settings"]["speed"] == "4" and len(drawn(browser)["field"]["holes"]) == 1


DROP = """
const [name, text, target] = arguments;
const data = new DataTransfer();
data.items.add(new File([text], name, {type: "application/octet-stream"}));
target.dispatchEvent(new DragEvent("drop", {dataTransfer: data, bubbles: true, cancelable: true}));
"""


CHOOSE = """
const [name, text, input] = arguments;
const data = new DataTransfer();
data.items.add(new File([text], name, {type: "text/csv"}));
input.files = data.files;
input.dispatchEvent(new Event("change"));
"""


def kml_of(ring_lonlat) -> str:
    coordinates = " ".join(f"{lon},{lat},0" for lon, lat in ring_lonlat)
    return (
        '<?xml version="1.0" encoding="UTF-8"?><kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
        "<Placemark><name>orchard</name><Polygon><outerBoundaryIs><LinearRing><coordinates>"
        f"{coordinates}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></Document></kml>"
    )


def test_drop_a_kml_download_its_waypoints_and_see_an_error_in_the_page(browser):
    lat, lon = 19.4679, -99.1929
    ring = [(lon, lat), (lon + 0.0006, lat), (lon + 0.0006, lat + 0.0004), (lon, lat + 0.0004), (lon, lat)]
    browser.execute_script(DROP, "orchard.kml", kml_of(ring), browser.find_element(By.ID, "map"))
    wait(browser, lambda d: plans(d) >= 1)
    assert drawn_polygon(browser).equals_exact(Polygon(ring), 1e-9)
    wait(browser, lambda d: d.find_element(By.ID, "status").text.startswith("planned"))

    browser.find_element(By.CSS_SELECTOR, '#downloads button[data-format="waypoints"]').click()
    target = browser.downloads / "orchard.waypoints"
    wait(browser, lambda d: target.is_file() and target.stat().st_size > 0)
    time.sleep(0.2)  # Chromium renames the finished download into place
    loader = mavwp.MAVWPLoader()
    assert loader.load(str(target)) > 10
    navs = [loader.wp(k) for k in range(1, loader.count()) if loader.wp(k).command == 16]
    field = Polygon(ring)
    assert navs and all(field.buffer(1e-7).contains(shapely.Point(w.y, w.x)) for w in navs)
    assert any(loader.wp(k).command == 216 for k in range(loader.count()))  # DO_SPRAYER

    drops = synthetic_drops(Paraboloid(0.5, 0.6), 3.0, 300, 0.02, seed=5)
    text = "x,y,z\n" + "\n".join(f"{x:.5f},{y:.5f},{z:.5f}" for x, y, z in drops)
    before = plans(browser)
    browser.find_element(By.CSS_SELECTOR, 'input[name="footprint"][value="sprinkler"]').click()
    browser.execute_script(CHOOSE, "drops.csv", text, browser.find_element(By.ID, "drops-input"))
    wait(
        browser,
        lambda d: d.find_element(By.CSS_SELECTOR, '#settings [name="paraboloid"]').get_attribute("value"),
    )
    a, b = map(
        float,
        browser.find_element(By.CSS_SELECTOR, '#settings [name="paraboloid"]')
        .get_attribute("value")
        .split(","),
    )
    assert a == pytest.approx(0.5, rel=0.03) and b == pytest.approx(0.6, rel=0.03)
    wait(
        browser,
        lambda d: plans(d) > before and d.execute_script("return page.planned && page.planned.method"),
    )
    altitude = float(
        browser.find_element(By.CSS_SELECTOR, '#settings [name="altitude"]').get_attribute("value")
    )
    radius_m = browser.execute_script("return page.planned.radius_m")
    assert radius_m == pytest.approx(Paraboloid(a, b).radius(altitude), rel=1e-6)
    browser.find_element(By.CSS_SELECTOR, 'input[name="footprint"][value="radius"]').click()

    radius = browser.find_element(By.CSS_SELECTOR, '#settings [name="radius"]')
    radius.clear()
    radius.send_keys("40\n")
    error = wait(browser, lambda d: d.find_element(By.ID, "error-field").text)
    assert "footprint radius 40.000 m does not fit inside the field" in error
    assert browser.find_element(By.ID, "error-settings").text == ""
    assert not browser.find_elements(By.CSS_SELECTOR, '#figures tr[data-figure="path_length_m"]')

    browser.execute_script(  # a number field would refuse the letters: make it a text field
        "arguments[0].type = 'text'; arguments[0].value = 'abc';"
        "arguments[0].dispatchEvent(new Event('change'))",
        radius,
    )
    error = wait(browser, lambda d: d.find_element(By.ID, "error-settings").text)
    assert error == "argument --radius: invalid float value: 'abc'"
    assert "wrong" in radius.get_attribute("class")

    browser.execute_script(DROP, "notes.txt", "hello", browser.find_element(By.ID, "map"))
    error = wait(browser, lambda d: d.find_element(By.ID, "error-file").text)
    assert "notes.txt: unknown field file type '.txt'" in error


def test_a_page_served_beyond_this_computer_works_through_its_token(tmp_path):
    with serving("--host", "127.0.0.2", "--tiles", "") as served:
        address = served.address
        assert address.startswith("http://127.0.0.2:") and "?token=" in address
        driver = start_browser(tmp_path, address)
        try:
            lat, lon = 19.4679, -99.1929
            ring = [
                (lon, lat),
                (lon + 0.0004, lat),
                (lon + 0.0004, lat + 0.0003),
                (lon, lat + 0.0003),
                (lon, lat),
            ]
            driver.execute_script(DROP, "pad.kml", kml_of(ring), driver.find_element(By.ID, "map"))
            wait(driver, lambda d: d.find_element(By.ID, "status").text.startswith("planned"))
            assert figure(driver, "coverage_reachable") >= 0.999
        finally:
            driver.quit()
        driver = start_browser(tmp_path / "bare", address.split("?")[0])  # the address without it
        try:
            error = wait(driver, lambda d: d.find_element(By.ID, "error-request").text)
            assert "token it printed" in error
        finally:
            driver.quit()
    assert "WARNING: listening on 127.0.0.2" in served.stderr and "Traceback" not in served.stderr


@pytest.mark.sitl
@pytest.mark.skipif(not sitl.available(), reason=sitl.why_missing())
def test_the_page_uploads_to_arducopter_sitl_with_progress_and_read_back(browser, tmp_path):
    lat, lon = sitl.HOME[:2]
    ring = [(lon, lat), (lon + 0.0004, lat), (lon + 0.0004, lat + 0.0003), (lon, lat + 0.0003), (lon, lat)]
    browser.execute_script(DROP, "pad.kml", kml_of(ring), browser.find_element(By.ID, "map"))
    wait(browser, lambda d: d.find_element(By.ID, "status").text.startswith("planned"))
    with sitl.Vehicle(tmp_path / "vehicle") as vehicle:
        vehicle.wait_ready()
        connect = browser.find_element(By.ID, "connect")
        connect.clear()
        connect.send_keys(vehicle.upload_address)
        browser.find_element(By.ID, "upload").click()
        log = wait(browser, lambda d: "uploaded and read back" in d.find_element(By.ID, "upload-log").text)
        log = browser.find_element(By.ID, "upload-log").text
        kept = sitl.download(vehicle, mavlink.MAV_MISSION_TYPE_MISSION)
    assert re.search(r"mission: \d+/\d+", log) and "mission: " in log and "items uploaded and verified" in log
    assert browser.find_element(By.ID, "error-upload").text == ""
    count = int(re.search(r"mission: (\d+) items uploaded and verified", log).group(1))
    assert len(kept) == count and any(item.command == mavlink.MAV_CMD_DO_SPRAYER for item in kept)
