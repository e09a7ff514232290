"""Browser check of the MLflow UI: the README's ``python -m aff.apps.track_ui`` serves a
store with a logged sweep point of two variants on 127.0.0.1; its REST API serves the
logged numbers, and headless Chromium sees the run, a metric and a table, the compare view
of the two variants' runs with their ``variant`` param, and the experiment opening on its
runs rather than MLflow 3's GenAI trace onboarding (which an untagged experiment shows).

The browser part is skipped (with a message) where /usr/bin/chromium or
/usr/bin/chromedriver is missing; .ci/run installs both from Debian's packages.
"""

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pandas as pd
import pytest
from mlflow import MlflowClient

from aff import track

pytestmark = pytest.mark.slow  # starts an MLflow server (and a browser)

CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")
STARTUP_SECONDS = 120
PAGE_SECONDS = 60
TABLE = pd.DataFrame({"prediction": ["effect", "object", "action"], "given": ["o + a", "a + e", "o + e"],
                      "bn_accuracy": [0.703125, 0.484375, 0.59375]})
METRICS = {"bn_object_acc": 0.484375, "object_nmi": 0.8125}
POINT = "object_k~7/bottleneck~3"
VARIANT = "ablation=pca,learn_seed=1"
# what MLflow 3 shows on an experiment it takes for GenAI development (its trace onboarding)
TRACE_ONBOARDING = "first trace"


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
    run_id = track.log_point("ui_check", POINT, {"cluster.object_k": "7", "variant": "base", "learn_seed": "0"},
                             METRICS, {"table1_argmax": TABLE}, [(csv, "tables_csv")], uri=uri)
    variant_id = track.log_point("ui_check", POINT, {"cluster.object_k": "7", "variant": VARIANT, "learn_seed": "1"},
                                 {**METRICS, "bn_object_acc": 0.40625}, {}, uri=uri, variant=VARIANT)
    # an experiment as MLflow makes it, without aff's experiment kind: the onboarding check's control
    client = MlflowClient(uri)
    untagged_id = client.create_experiment("ui_untagged", artifact_location=(folder / "untagged").as_uri())
    client.set_terminated(client.create_run(untagged_id, run_name="untagged_run").info.run_id)
    port = _free_port()
    env = {**os.environ, "MLFLOW_TRACKING_URI": uri}
    log = open(folder / "server.log", "w")
    process = subprocess.Popen(
        [sys.executable, "-m", "aff.apps.track_ui", "experiment=smoke", "exp_name=ui_check", f"tracking.ui_port={port}",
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
        yield {"base": base, "run_id": run_id, "variant_id": variant_id, "experiment_id": experiment["experiment_id"],
               "untagged_id": untagged_id}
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
                 {"experiment_ids": [server["experiment_id"]],
                  "filter": f"tags.`aff.point` = '{POINT}' and tags.`aff.variant` = 'base'"})
    assert [r["info"]["run_id"] for r in found["runs"]] == [server["run_id"]]
    run = _get(f"{server['base']}/api/2.0/mlflow/runs/get?run_id={server['run_id']}")["run"]
    metrics = {m["key"]: m["value"] for m in run["data"]["metrics"]}
    assert metrics == METRICS
    artifacts = _get(f"{server['base']}/api/2.0/mlflow/artifacts/list?run_id={server['run_id']}&path=tables")
    assert [f["path"] for f in artifacts["files"]] == ["tables/table1_argmax.json"]


def _body_text(driver) -> str:
    from selenium.webdriver.common.by import By

    return driver.find_element(By.TAG_NAME, "body").text


def _wait_for(driver, *texts: str) -> str:
    """The page's text once any of ``texts`` shows (the UI renders long after the page loads)."""
    from selenium.webdriver.support.ui import WebDriverWait

    WebDriverWait(driver, PAGE_SECONDS).until(lambda d: any(t in _body_text(d) for t in texts))
    return _body_text(driver)


@pytest.fixture()
def browser(tmp_path):
    if not (CHROMIUM.exists() and CHROMEDRIVER.exists()):
        pytest.skip("headless Chromium check skipped: /usr/bin/chromium or /usr/bin/chromedriver missing "
                    "(apt-get install chromium chromium-driver)")
    # its profile in the test's tmp_path, which pytest prunes (it keeps the last three runs'),
    # not in a new folder of /tmp per test that nothing removes
    driver = _browser(tmp_path / "chromium-profile")
    driver.set_page_load_timeout(PAGE_SECONDS)
    try:
        yield driver
    finally:
        driver.quit()


def _browser(profile: Path):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--window-size=1400,1000", f"--user-data-dir={profile}"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)


def test_ui_shows_the_run_a_metric_and_a_table(server, browser):
    page = f"{server['base']}/#/experiments/{server['experiment_id']}/runs/{server['run_id']}"
    browser.get(page)
    text = _wait_for(browser, "bn_object_acc")
    assert POINT in text
    assert "0.484375" in text or "0.4844" in text
    browser.get(f"{page}/artifacts/tables_csv/table1_argmax.csv")
    text = _wait_for(browser, "bn_accuracy")
    assert "a + e" in text and "0.703125" in text


def test_compare_view_lines_up_two_variants_by_their_variant_param(server, browser):
    runs, experiments = json.dumps([server["run_id"], server["variant_id"]]), json.dumps([server["experiment_id"]])
    browser.get(f"{server['base']}/#/compare-runs?runs={runs}&experiments={experiments}")
    text = _wait_for(browser, VARIANT)
    assert "variant" in text.split() and "base" in text.split()
    assert "learn_seed" in text
    assert f"{VARIANT}/{POINT}" in text  # the variant's run, by its name


def test_experiment_opens_on_its_runs_not_the_trace_onboarding(server, browser):
    # the control first: MLflow's own default (no experiment kind) shows the onboarding
    browser.get(f"{server['base']}/#/experiments/{server['untagged_id']}")
    assert TRACE_ONBOARDING in _wait_for(browser, TRACE_ONBOARDING, "untagged_run")
    browser.get(track.experiment_page(server["base"], server["experiment_id"]))
    text = _wait_for(browser, TRACE_ONBOARDING, f"{VARIANT}/{POINT}")
    assert TRACE_ONBOARDING not in text
    assert POINT in text
