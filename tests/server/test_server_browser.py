"""The KB browser in a real browser: Debian's headless Chromium, driven by selenium, on a
`rocs serve` subprocess. Fills the substitution form and reads the answer; saves
screenshots (into ``$ROCS_SCREENSHOTS`` when set, as for docs/screenshots/)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support import expected_conditions
from selenium.webdriver.support.ui import Select, WebDriverWait

CHROMEDRIVER = "/usr/bin/chromedriver"
CHROMIUM = "/usr/bin/chromium"


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--window-size=1400,1000", f"--user-data-dir={tmp_path_factory.mktemp('chromium-profile')}"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_page_load_timeout(60)
    yield driver
    driver.quit()


@pytest.fixture(scope="module")
def shots(tmp_path_factory) -> Path:
    out = Path(os.environ["ROCS_SCREENSHOTS"]) if os.environ.get("ROCS_SCREENSHOTS") else tmp_path_factory.mktemp("screenshots")
    out.mkdir(parents=True, exist_ok=True)
    return out


def _submit(driver, button_id: str) -> None:
    """Click a form's button and wait until the answer page has replaced this one."""
    page = driver.find_element(By.TAG_NAME, "html")
    driver.find_element(By.ID, button_id).click()
    WebDriverWait(driver, 60).until(expected_conditions.staleness_of(page))


def _follow(driver, link_text: str) -> None:
    page = driver.find_element(By.TAG_NAME, "html")
    driver.find_element(By.LINK_TEXT, link_text).click()
    WebDriverWait(driver, 60).until(expected_conditions.staleness_of(page))


def _full_page(driver, path: Path) -> None:
    height = driver.execute_script("return document.documentElement.scrollHeight")
    driver.set_window_size(1400, min(max(height, 600), 2400))
    driver.save_screenshot(str(path))
    driver.set_window_size(1400, 1000)


def test_substitution_form_gives_the_ranking(browser, served_real, shots):
    _, base = served_real
    browser.get(f"{base}/browse/substitute")
    Select(browser.find_element(By.ID, "missing")).select_by_value("tray")
    field = browser.find_element(By.ID, "available")
    field.clear()
    field.send_keys("plate, book, ball")
    _submit(browser, "rank")
    assert browser.find_element(By.ID, "substitute").text == "book"
    rows = browser.find_elements(By.CSS_SELECTOR, "#ranking tbody tr")
    assert [r.find_element(By.CSS_SELECTOR, "td.cand").text for r in rows] == ["book", "plate", "ball"]
    assert [r.find_element(By.CSS_SELECTOR, "td.score").text for r in rows] == ["10700", "6500", "2500"]
    assert "containment_0 2000" in rows[0].find_element(By.CSS_SELECTOR, "td.why").text
    _full_page(browser, shots / "browser-substitution.png")

    Select(browser.find_element(By.ID, "task")).select_by_value("serve")
    _submit(browser, "rank")
    assert "task serve" in browser.find_element(By.ID, "verdict").text


def test_overview_class_instance_and_sparql_pages(browser, served_real, shots):
    _, base = served_real
    browser.get(base + "/")
    heat = browser.find_element(By.ID, "heat-physical")
    assert heat.find_elements(By.CSS_SELECTOR, "tbody tr") and "hollowness_3" in heat.text
    _full_page(browser, shots / "browser-overview.png")

    _follow(browser, "cup")
    assert browser.find_element(By.CSS_SELECTOR, "h1 .name").text == "cup"
    _follow(browser, "cup_1")
    assert "Measurements per repetition" in browser.page_source
    _full_page(browser, shots / "browser-instance.png")

    browser.get(f"{base}/browse/sparql")
    assert "containment_3" in browser.find_element(By.ID, "query").get_attribute("value")
    _submit(browser, "run")
    cells = [td.text for td in browser.find_elements(By.CSS_SELECTOR, "#results td")]
    assert cells == ["cup", "0.9", "to_go_cup", "0.9"]
    _full_page(browser, shots / "browser-sparql.png")
