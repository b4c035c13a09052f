"""A minimal headless-Chromium driver over the DevTools protocol (tests only).

Starts Debian's chromium with the flags this workplace needs, opens a page, and returns console
errors, image states and a screenshot. No browser download: it uses /usr/bin/chromium or skips.
"""

from __future__ import annotations

import base64
import json
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import httpx

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--disable-quic", "--remote-debugging-port=0"]


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def inspect_page(url: str, screenshot: Path, timeout_s: float = 60.0, script: str | None = None,
                 window: str = "1400,1000") -> dict:
    """Load ``url``; return {'errors': [...], 'images': [[src, complete, naturalWidth], ...], 'scripts': n, 'text': str}.

    ``script``: a JavaScript expression evaluated after the load (a promise is awaited); its JSON-ready
    value is returned as ``info['script']``, and the screenshot is taken after it.
    """
    from websockets.sync.client import connect

    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    proc = subprocess.Popen([chromium(), *FLAGS, f"--user-data-dir={profile}", f"--window-size={window}",
                             "--autoplay-policy=no-user-gesture-required", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        port_file = Path(profile) / "DevToolsActivePort"
        deadline = time.monotonic() + timeout_s
        while not port_file.exists() or not port_file.read_text().strip():
            if time.monotonic() > deadline or proc.poll() is not None:
                raise RuntimeError("chromium did not start its DevTools endpoint")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        targets = httpx.get(f"http://127.0.0.1:{port}/json/list", timeout=10).json()
        ws_url = next(t["webSocketDebuggerUrl"] for t in targets if t["type"] == "page")
        errors: list[str] = []
        with connect(ws_url, max_size=64 * 2**20, open_timeout=timeout_s) as ws:
            ids = iter(range(1, 10**6))

            def call(method, **params):
                mid = next(ids)
                ws.send(json.dumps({"id": mid, "method": method, "params": params}))
                while True:
                    msg = json.loads(ws.recv(timeout=timeout_s))
                    _collect(msg, errors)
                    if msg.get("id") == mid:
                        return msg.get("result", {})

            for m in ("Runtime.enable", "Log.enable", "Page.enable"):
                call(m)
            call("Page.navigate", url=url)
            while True:
                msg = json.loads(ws.recv(timeout=timeout_s))
                _collect(msg, errors)
                if msg.get("method") == "Page.loadEventFired":
                    break
            js = ("JSON.stringify({images: Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, "
                  "i.naturalWidth]), scripts: document.scripts.length, text: document.body.innerText})")
            info = json.loads(call("Runtime.evaluate", expression=js, returnByValue=True)["result"]["value"])
            if script is not None:
                res = call("Runtime.evaluate", expression=script, returnByValue=True, awaitPromise=True)
                info["script"] = res.get("result", {}).get("value", res.get("exceptionDetails"))
            shot = call("Page.captureScreenshot", format="png")
            screenshot.write_bytes(base64.b64decode(shot["data"]))
        info["errors"] = errors
        return info
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)


def _collect(msg: dict, errors: list[str]) -> None:
    method = msg.get("method")
    p = msg.get("params", {})
    if method == "Runtime.exceptionThrown":
        errors.append(str(p.get("exceptionDetails", {}).get("text")))
    elif method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
        errors.append(str(p.get("args")))
    elif method == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
        errors.append(str(p["entry"].get("text")) + " " + str(p["entry"].get("url", "")))
