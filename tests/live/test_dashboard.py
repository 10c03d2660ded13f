"""Dashboard: HTTP API and WebSocket on loopback, token rules, and a real browser (chromium)."""

from __future__ import annotations

import asyncio
import json
import os
import urllib.error
import urllib.request
from pathlib import Path

import pytest

from .conftest import K001, need_binary, scenario_001, wait_for

NEW_K = [-15000.5, -3000.25, -30.0]


def _url(st, path: str) -> str:
    return f"http://127.0.0.1:{st.endpoints.http[1]}{path}"


def _csrf(st) -> str:
    """The CSRF token embedded in a freshly loaded page (what the page's script sends)."""
    import re

    html = urllib.request.urlopen(_url(st, "/"), timeout=5).read().decode()
    return re.search(r'name="pendulab-csrf" content="([^"]+)"', html).group(1)


def _post(st, path: str, body, token: str | None = None, csrf: str | bool = True,
          content_type: str = "application/json", headers: dict | None = None):
    hdr = {"Content-Type": content_type, **(headers or {})}
    if csrf is True:
        csrf = _csrf(st)
    if csrf:
        hdr["X-CSRF-Token"] = csrf
    if token:
        hdr["X-Pendulab-Token"] = token
    data = body if isinstance(body, bytes) else json.dumps(body).encode()
    req = urllib.request.Request(_url(st, path), data=data, method="POST", headers=hdr)
    try:
        with urllib.request.urlopen(req, timeout=5) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def _raw_get(st, path: str, host: str) -> int:
    import http.client

    c = http.client.HTTPConnection("127.0.0.1", st.endpoints.http[1], timeout=5)
    try:
        c.putrequest("GET", path, skip_host=True)
        c.putheader("Host", host)
        c.endheaders()
        return c.getresponse().status
    finally:
        c.close()


def test_assets_are_bundled_and_served(live):
    html = urllib.request.urlopen(_url(live, "/"), timeout=5).read().decode()
    assert "/static/app.js" in html and "http" not in html.replace("http-equiv", "")  # no CDN
    js = urllib.request.urlopen(_url(live, "/static/app.js"), timeout=5).read().decode()
    assert "WebSocket" in js
    with pytest.raises(urllib.error.HTTPError):
        urllib.request.urlopen(_url(live, "/static/..%2Fserver.py"), timeout=5)
    info = json.loads(urllib.request.urlopen(_url(live, "/api/info"), timeout=5).read())
    assert info["states"] == ["theta", "theta_dot", "phi_dot"]
    assert "K0" in info["editable"] and info["token_required"] is False


def test_gain_write_goes_through_the_same_validation(live, restore_gains):
    code, body = _post(live, "/api/write", {"changes": {"K0": 1000.0}})
    assert code == 400 and "unstable" in body["error"]
    assert body["gains"]["K0"] == K001[0]          # the reply carries the value in use
    assert live.loop.gains["K0"] == K001[0]
    for blank in ("", " ", None, "abc", [1]):       # blank / non-numeric: refused by the server too
        code, body = _post(live, "/api/write", {"changes": {"swing_gain": blank}})
        assert code == 400 and "expected a number" in body["error"], blank
    assert live.loop.gains["swing_gain"] == -0.5
    code, body = _post(live, "/api/write", {"changes": dict(zip(["K0", "K1", "K2"], NEW_K, strict=True))})
    assert code == 200 and body["ok"]
    assert live.call(lambda: list(live.loop.stepper.controller.stabilizer.K)) == NEW_K
    code, body = _post(live, "/api/command", {"command": "explode"})
    assert code == 400 and "unknown command" in body["error"]


def test_websocket_streams_moving_state(live):
    import aiohttp

    url = _url(live, "/ws") + "?csrf=" + _csrf(live)

    async def go():
        async with aiohttp.ClientSession() as s, s.ws_connect(url) as ws:
            msgs = [json.loads((await ws.receive()).data) for _ in range(10)]
        return msgs

    msgs = asyncio.run(go())
    ts = [m["t"] for m in msgs]
    assert ts == sorted(ts) and ts[-1] > ts[0]
    assert set(msgs[0]["x"]) == {"theta", "theta_dot", "phi_dot"}


def test_beyond_loopback_needs_allow_remote_and_a_token():
    from pendulab.errors import ParameterError
    from pendulab.live.loop import LiveLoop
    from pendulab.live.server import LiveServer, ServerThread

    lp = LiveLoop(scenario_001())
    with pytest.raises(ParameterError, match="allow_remote"):
        LiveServer(lp, modbus=None, http=("0.0.0.0", 0))
    srv = LiveServer(lp, modbus=None, http=("0.0.0.0", 0), allow_remote=True)
    assert srv.token and len(srv.token) >= 16 and any(srv.token in line for line in srv.endpoints.lines())
    for bad in ("", "   ", "s3cret"):
        with pytest.raises(ParameterError, match="token"):
            LiveServer(lp, modbus=None, http=("0.0.0.0", 0), allow_remote=True, token=bad)
    # same rules on loopback with an explicit token (the test stays on 127.0.0.1)
    tok = "s3cret-s3cret-s3cret"
    with ServerThread(LiveServer(lp, modbus=None, http=("127.0.0.1", 0), token=tok)) as st:
        assert _post(st, "/api/command", {"command": "push"})[0] == 403
        assert _post(st, "/api/command", {"command": "push"}, token="wrong")[0] == 403
        assert _post(st, "/api/command", {"command": "push"}, token=tok)[0] == 200
        assert _post(st, "/api/write", {"changes": {"mode": 2}}, token=tok)[0] == 200
        assert _post(st, "/api/write", {"changes": {"mode": 1}}, token=tok, csrf=False)[0] == 403
        assert lp.mode == 2


def test_host_origin_content_type_and_csrf_are_checked(live):
    """DNS rebinding (a foreign Host), cross-origin POSTs, simple (non-JSON) bodies and a
    missing or forged CSRF token are refused; nothing changes."""
    port = live.endpoints.http[1]
    before = dict(live.loop.gains)
    assert _raw_get(live, "/api/state", f"127.0.0.1:{port}") == 200
    assert _raw_get(live, "/api/state", f"localhost:{port}") == 200
    assert _raw_get(live, "/api/state", f"attacker.example:{port}") == 403   # rebinding
    assert _raw_get(live, "/", f"127.0.0.1:{port + 1}") == 403               # wrong port
    assert _raw_get(live, "/", "") == 403
    body = {"changes": {"swing_gain": 0.0}}
    assert _post(live, "/api/write", body, headers={"Origin": "http://127.0.0.1:1"})[0] == 403
    assert _post(live, "/api/write", body, headers={"Origin": "null"})[0] == 403
    assert _post(live, "/api/write", json.dumps(body).encode(), content_type="text/plain")[0] == 415
    assert _post(live, "/api/write", b"changes=1", content_type="application/x-www-form-urlencoded")[0] == 415
    assert _post(live, "/api/write", body, csrf=False)[0] == 403
    assert _post(live, "/api/write", body, csrf="forged.0123456789abcdef0123456789abcdef")[0] == 403
    assert _post(live, "/api/command", {"command": "stop"}, csrf=False)[0] == 403
    ok = _post(live, "/api/write", {"changes": {"mode": 1}}, headers={"Origin": f"http://127.0.0.1:{port}"})
    assert ok[0] == 200
    assert live.loop.gains == before and live.loop.running


def test_host_allowed_rules():
    from pendulab.live.dashboard import host_allowed

    assert host_allowed("127.0.0.1:8050", "127.0.0.1", 8050)
    assert host_allowed("[::1]:8050", "127.0.0.1", 8050)
    assert host_allowed("localhost:8050", "::1", 8050)
    assert not host_allowed("rebind.example:8050", "127.0.0.1", 8050)
    assert not host_allowed("10.0.0.5:8050", "127.0.0.1", 8050)
    assert host_allowed("10.0.0.5:8050", "0.0.0.0", 8050)
    assert not host_allowed("10.0.0.6:8050", "10.0.0.5", 8050)
    assert host_allowed("rig.lab:8050", "0.0.0.0", 8050, allowed_hosts=("rig.lab",))
    assert not host_allowed("127.0.0.1", "127.0.0.1", 8050)           # port 80 implied
    assert not host_allowed("127.0.0.1:80:1", "127.0.0.1", 8050)


def test_events_are_in_the_api_and_the_websocket(live, restore_gains):
    import aiohttp

    _post(live, "/api/write", {"changes": {"K0": 1000.0}})   # refused
    evs = json.loads(urllib.request.urlopen(_url(live, "/api/events"), timeout=5).read())
    last = evs[-1]
    assert last["field"] == "K0" and last["new"] == 1000.0 and not last["ok"] and last["source"] == "http"
    assert last["peer"].startswith("127.0.0.1:") and last["old"] == live.loop.gains["K0"]
    url = _url(live, "/ws") + "?csrf=" + _csrf(live)

    async def go():
        async with aiohttp.ClientSession() as s, s.ws_connect(url) as ws:
            return json.loads((await ws.receive()).data)

    first = asyncio.run(go())
    assert any(e["seq"] == last["seq"] for e in first["events"])


# ------------------------------------------------------------------ browser
def _browser():
    need_binary("chromium")
    pw = pytest.importorskip("playwright.sync_api")
    return pw


def test_browser_sees_the_pendulum_move_and_a_gain_change_take_effect(live, restore_gains, tmp_path):
    pw = _browser()
    shot = Path(os.environ.get("PENDULAB_SCREENSHOT", tmp_path / "dashboard.png"))
    with pw.sync_playwright() as p:
        b = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True,
                              args=["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                                    "--disable-component-update", "--disable-sync", "--no-first-run"])
        try:
            # bypass_csp: playwright's wait_for_function evaluates strings, which the page's own
            # Content-Security-Policy (no eval) forbids
            page = b.new_page(viewport={"width": 1400, "height": 900}, bypass_csp=True)
            errors = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(_url(live, "/"))
            page.wait_for_function("window.pendulab && window.pendulab.messages > 3", timeout=15000)
            # a push makes the motion visible on the canvas
            page.click("#btn-push")
            img1 = page.evaluate("document.getElementById('pendulum').toDataURL()")
            t1 = page.evaluate("window.pendulab.last.t")
            page.wait_for_function(f"window.pendulab.last.t > {t1} + 0.3", timeout=15000)
            img2 = page.evaluate("document.getElementById('pendulum').toDataURL()")
            assert img1 != img2                                   # the drawing changed
            # updates per second as the page counts them (configured 30/s)
            page.wait_for_function("window.pendulab.rate >= 20", timeout=15000)
            # edit K0..K2 in the form and apply: the running loop uses them
            for i, k in enumerate(NEW_K):
                page.fill(f"#gain-K{i}", str(k))
            page.click("#btn-apply")
            page.wait_for_function("document.getElementById('message').textContent === 'applied'",
                                   timeout=10000)
            wait_for(lambda: live.call(lambda: list(live.loop.stepper.controller.stabilizer.K)) == NEW_K,
                     what="new gains in the loop")
            # an unstable gain is refused with the reason shown
            page.fill("#gain-K0", "1000")
            page.click("#btn-apply")
            page.wait_for_function("document.getElementById('message').textContent.includes('unstable')",
                                   timeout=10000)
            assert live.loop.gains["K0"] == NEW_K[0]
            # after the refusal the field shows the gain in use, not the refused 1000
            page.wait_for_function(f"Number(document.getElementById('gain-K0').value) === {NEW_K[0]}",
                                   timeout=10000)
            n_events = len(live.loop.events)
            bad_inputs = (("", "empty"), ("   ", "empty"), ("abc", "not a number"), ("1e", "not a number"))
            for text, why in bad_inputs:
                page.fill("#gain-swing_gain", text)
                page.click("#btn-apply")
                page.wait_for_function(
                    f"document.getElementById('message').textContent.includes('{why}')", timeout=10000)
            assert len(live.loop.events) == n_events        # nothing was sent
            assert live.loop.gains["swing_gain"] == -0.5
            # the event log shows the writes and the refusal (peer, field, old -> new)
            page.wait_for_function("document.querySelectorAll('#events li.refused').length >= 1",
                                   timeout=10000)
            log_text = page.inner_text("#events")
            assert "K0" in log_text and "REFUSED" in log_text and "127.0.0.1:" in log_text
            # one quantity per trend chart, each with its unit; the readout uses the same units
            labels = page.eval_on_selector_all("#trend-panel canvas",
                                               "cs => cs.map(c => c.getAttribute('aria-label'))")
            assert labels == ["trend of theta in deg", "trend of theta_dot in deg/s",
                              "trend of phi_dot in deg/s", "trend of V in V"]
            readout = page.inner_text("#readout")
            assert "deg/s" in readout and "deg" in readout
            page.wait_for_function("document.getElementById('light-stab').classList.contains('on')",
                                   timeout=10000)
            page.screenshot(path=str(shot))
            assert not errors, errors
        finally:
            b.close()
    assert shot.stat().st_size > 10000


HOSTILE = """<!DOCTYPE html><html><body>
<iframe name="sink"></iframe>
<form id="f1" method="POST" action="{T}/api/command" enctype="text/plain" target="sink">
<input name='{{"command":"stop","pad":"' value='"}}'></form>
<form id="f2" method="POST" action="{T}/api/write" target="sink">
<input name="changes" value="swing_gain=0"></form>
<script>
window.results = {{}};
(async () => {{
  const body = JSON.stringify({{changes: {{swing_gain: 0}}}});
  try {{ await fetch("{T}/api/write", {{method: "POST", mode: "no-cors",
        headers: {{"Content-Type": "text/plain"}}, body}}); window.results.nocors = "sent"; }}
  catch (e) {{ window.results.nocors = "error"; }}
  try {{ await fetch("{T}/api/write", {{method: "POST", headers: {{"Content-Type": "application/json"}},
        body}}); window.results.cors = "answered"; }}
  catch (e) {{ window.results.cors = "blocked"; }}
  try {{ await fetch("{T}/api/command", {{method: "POST", mode: "no-cors",
        body: JSON.stringify({{command: "stop"}})}}); }} catch (e) {{}}
  await new Promise((ok) => {{
    const ws = new WebSocket("{W}/ws");
    ws.onmessage = () => {{ window.results.ws = "message"; }};
    ws.onerror = () => {{ window.results.ws = window.results.ws || "error"; }};
    ws.onclose = () => ok();
    setTimeout(ok, 3000);
  }});
  document.getElementById("f1").submit();
  await new Promise((ok) => setTimeout(ok, 500));
  document.getElementById("f2").submit();
  await new Promise((ok) => setTimeout(ok, 500));
  window.results.done = true;
}})();
</script></body></html>"""


def _serve_page(html: str):
    """Serve ``html`` at / from another loopback port (the hostile site); returns (server, url)."""
    import http.server
    import threading

    class H(http.server.BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 - http.server's API
            data = html.encode()
            self.send_response(200)
            self.send_header("Content-Type", "text/html")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def log_message(self, *a):  # quiet
            pass

    srv = http.server.ThreadingHTTPServer(("127.0.0.1", 0), H)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    return srv, f"http://127.0.0.1:{srv.server_address[1]}/"


def test_hostile_page_in_chromium_changes_nothing(live):
    """A page from another local port tries a no-cors text/plain fetch, a CORS JSON fetch, two
    HTML form POSTs and a WebSocket; a page reached through a rebound host name loads the
    dashboard itself.  Nothing changes, and the refusals are counted."""
    pw = _browser()
    port = live.endpoints.http[1]
    target = f"http://127.0.0.1:{port}"
    srv, url = _serve_page(HOSTILE.format(T=target, W=f"ws://127.0.0.1:{port}"))
    lp = live.loop
    before = (dict(lp.gains), lp.running, lp.mode, lp.audit_seq)
    refused0 = sum(live.server.dashboard.refused.values())
    try:
        with pw.sync_playwright() as p:
            b = p.chromium.launch(executable_path="/usr/bin/chromium", headless=True,
                                  args=["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                                        "--disable-component-update", "--disable-sync", "--no-first-run",
                                        "--host-resolver-rules=MAP rebind.test 127.0.0.1"])
            try:
                page = b.new_page()
                page.goto(url)
                page.wait_for_function("window.results && window.results.done === true", timeout=20000)
                results = page.evaluate("window.results")
                # DNS rebinding: the attacker's name now resolves to this machine
                resp = page.goto(f"http://rebind.test:{port}/api/state")
                rebind_status = resp.status if resp else None
            finally:
                b.close()
    finally:
        srv.shutdown()
    assert results["cors"] == "blocked" and results.get("ws") != "message"
    assert rebind_status == 403
    assert (dict(lp.gains), lp.running, lp.mode, lp.audit_seq) == before     # nothing changed
    refused = live.server.dashboard.refused
    assert sum(refused.values()) - refused0 >= 5, refused
    assert any("Origin" in k for k in refused) and any("Host" in k for k in refused)
