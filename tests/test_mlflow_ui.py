"""Browser check of the MLflow UI: the README's ``python -m aff.apps.track_ui`` serves a
store with a logged sweep point on 127.0.0.1; its REST API serves the logged numbers,
and headless Chromium sees the run, a metric and a table.

The browser part is skipped (with a message) where /usr/bin/chromium or
/usr/bin/chromedriver is missing; .ci/run installs both from Debian's packages.
"""

import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import pandas as pd
import pytest

from aff import track

CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")
STARTUP_SECONDS = 120
PAGE_SECONDS = 60
TABLE = pd.DataFrame({"prediction": ["effect", "object", "action"], "given": ["o + a", "a + e", "o + e"],
                      "bn_accuracy": [0.703125, 0.484375, 0.59375]})
METRICS = {"bn_object_acc": 0.484375, "object_nmi": 0.8125}
POINT = "object_k~7/bottleneck~3"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, payload: dict | None = None) -> dict:
    data = json.dumps(payload).encode() if payload is not None else None
    request = urllib.request.Request(url, data=data, headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(request, timeout=10) as response:
        return json.loads(response.read())


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mlflow_ui")
    uri = f"sqlite:///{folder / 'mlflow.db'}"
    csv = folder / "tables_csv" / "table1_argmax.csv"
    csv.parent.mkdir()
    TABLE.to_csv(csv, index=False)
    run_id = track.log_point("ui_check", POINT, {"cluster.object_k": "7"}, METRICS, {"table1_argmax": TABLE},
                             [(csv.parent, "tables_csv")], uri=uri)
    port = _free_port()
    env = {**os.environ, "MLFLOW_TRACKING_URI": uri}
    log = open(folder / "server.log", "w")
    process = subprocess.Popen(
        [sys.executable, "-m", "aff.apps.track_ui", "experiment=smoke", f"tracking.ui_port={port}",
         f"hydra.run.dir={folder / 'hydra'}"],
        env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + STARTUP_SECONDS
        while True:
            try:
                urllib.request.urlopen(f"{base}/health", timeout=2)
                break
            except (urllib.error.URLError, ConnectionError, TimeoutError):
                if process.poll() is not None or time.monotonic() > deadline:
                    log.flush()
                    raise RuntimeError(f"MLflow UI did not come up on {base}: "
                                       f"{(folder / 'server.log').read_text()[-3000:]}")
                time.sleep(0.5)
        experiment = _get(f"{base}/api/2.0/mlflow/experiments/get-by-name?experiment_name=ui_check")["experiment"]
        yield {"base": base, "run_id": run_id, "experiment_id": experiment["experiment_id"]}
    finally:
        # the whole process group: the server and its uvicorn worker
        os.killpg(process.pid, signal.SIGTERM)
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=10)
        log.close()


def test_rest_api_serves_the_logged_numbers(server):
    found = _get(f"{server['base']}/api/2.0/mlflow/runs/search",
                 {"experiment_ids": [server["experiment_id"]], "filter": f"tags.`aff.point` = '{POINT}'"})
    assert [r["info"]["run_id"] for r in found["runs"]] == [server["run_id"]]
    run = _get(f"{server['base']}/api/2.0/mlflow/runs/get?run_id={server['run_id']}")["run"]
    metrics = {m["key"]: m["value"] for m in run["data"]["metrics"]}
    assert metrics == METRICS
    artifacts = _get(f"{server['base']}/api/2.0/mlflow/artifacts/list?run_id={server['run_id']}&path=tables")
    assert [f["path"] for f in artifacts["files"]] == ["tables/table1_argmax.json"]


def _browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--window-size=1400,1000", f"--user-data-dir={tempfile.mkdtemp(prefix='chromium-')}"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)


@pytest.mark.skipif(not (CHROMIUM.exists() and CHROMEDRIVER.exists()),
                    reason="headless Chromium check skipped: /usr/bin/chromium or /usr/bin/chromedriver missing "
                           "(apt-get install chromium chromium-driver)")
def test_ui_shows_the_run_a_metric_and_a_table(server):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    driver = _browser()
    driver.set_page_load_timeout(PAGE_SECONDS)
    page = f"{server['base']}/#/experiments/{server['experiment_id']}/runs/{server['run_id']}"

    def body_text(d):
        return d.find_element(By.TAG_NAME, "body").text

    try:
        driver.get(page)
        WebDriverWait(driver, PAGE_SECONDS).until(lambda d: "bn_object_acc" in body_text(d))
        text = body_text(driver)
        assert POINT in text
        assert "0.484375" in text or "0.4844" in text
        driver.get(f"{page}/artifacts/tables_csv/table1_argmax.csv")
        WebDriverWait(driver, PAGE_SECONDS).until(lambda d: "bn_accuracy" in body_text(d))
        text = body_text(driver)
        assert "a + e" in text and "0.703125" in text
    finally:
        driver.quit()
