"""A study's cluster and members, attacked and faulted (issue 27, items 2, 7 and 9).

* The local cluster `sweep()` starts is the owner's alone: a running study's real
  scheduler and worker (processes on 127.0.0.1) refuse a client without the study's
  credentials, serve no HTTP route, and keep their scratch in a private folder removed
  after; the study's own client runs code there (the control).
* A member that never ends (a ZeroOrderHold sampling every 1e-9 s over 5 s: 5e9 sample
  hits, beyond any machine) is ended by its timeout, failed with the message and its
  partial rows kept, while the other members complete with their exact values. No
  assertion depends on how fast the machine is: the endless member cannot finish
  anywhere, and the loop's check ends it whatever the limit.
* A `--scheduler` address of a wrong form is one StudyError line, and an HTTP server at
  the address (which accepts the connection and never answers as Dask) is one too.

Expected values: diagrams/sampled_p.yaml's exact discretisation (its header: at the
sample times y[n+1] = a y[n] + (1 - a) K_plant Kp (r - y[n]), a = exp(-Ts / tau)), the
same member run alone by `simulate` (bit for bit), and for a partial result the rows a
run that stops at its last time gives (the normal mode, the accelerated mode's reference).
"""

from __future__ import annotations

import contextlib
import http.server
import os
import stat
import threading
import urllib.error
import urllib.request

import numpy as np
import pytest

import blocksim
from blocksim.errors import DiagramFileError, OptionError, SimulationError
from blocksim.study import StudyError
from blocksim.study import cluster as cluster_module

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLED = os.path.join(HERE, "..", "..", "diagrams", "sampled_p.yaml")
MSD = os.path.join(HERE, "..", "..", "diagrams", "msd.yaml")
METRICS = {"y1": "at(y.out, 0.25)", "y2": "at(y.out, 0.5)"}
ENDLESS = 1e-9                       # s: the sample period no run of 5 s can get through
TAU, K_PLANT, KP, R = 1.0, 2.0, 1.5, 1.0   # diagrams/sampled_p.yaml's parameters


def sampled(ts, n):
    """y at the n-th sample of sampled_p with period ts: its exact discretisation,
    y[n] = c / (1 - b) (1 - b^n), b = a - (1 - a) K Kp, c = (1 - a) K Kp r."""
    one_minus_a = -np.expm1(-ts / TAU)
    gain = K_PLANT * KP
    b_log = np.log1p(-one_minus_a * (1 + gain))
    return gain * R / (1 + gain) * -np.expm1(np.asarray(n) * b_log)


def direct(ts):
    """The member's metrics from a plain run (the study must give these bit for bit)."""
    r = blocksim.simulate(blocksim.load(SAMPLED, {"Ts": ts}))
    y = r["y.out"]
    return [float(np.interp(0.25, r.t, y)), float(np.interp(0.5, r.t, y))]


def check_finished_member(row, ts=0.25):
    assert row["status"] == "ok" and row["error"] == ""
    assert [row["y1"], row["y2"]] == direct(ts)                         # bit for bit
    exact = sampled(ts, [0.25 / ts, 0.5 / ts])                      # samples at 0.25, 0.5 s
    assert [row["y1"], row["y2"]] == pytest.approx(exact, abs=1e-7)


def check_timed_out_member(row, limit):
    assert row["status"] == "failed"
    assert row["error"].startswith(f"timed out after {limit:g} s (wall clock) at t = ")
    assert np.isnan(row["y1"]) and np.isnan(row["y2"])


# ---- item 2: the local cluster ------------------------------------------------------
def refused_over_http(port, route):
    """True if the route does not answer on 127.0.0.1:port (404, or no server)."""
    try:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}{route}", timeout=30) as reply:
            reply.read()
    except urllib.error.HTTPError as err:
        return err.code == 404
    except OSError:
        return True
    return False


def attack(client) -> dict:
    """Attack the cluster of `client` (the study's own) as another local user would."""
    import distributed
    address = client.scheduler.address
    info = client.scheduler_info()
    seen = {"address": address}
    # the control: with the study's credentials, code runs in the worker
    scratch = client.run(lambda dask_worker: dask_worker.local_directory)
    (worker_dir,) = scratch.values()                       # .../dask-scratch-space/worker-*
    seen["scratch"] = os.path.dirname(os.path.dirname(worker_dir))
    st = os.stat(seen["scratch"])
    seen["scratch_mode"] = (stat.S_IMODE(st.st_mode), st.st_uid)
    # a plain Dask client on the scheduler's port, and one with TLS credentials of its own
    # (an attacker can make those): both refused
    seen["refused"] = []
    host_port = address.split("://", 1)[1]
    for attempt, security in (("tcp://" + host_port, None),
                              ("tls://" + host_port, distributed.Security.temporary())):
        try:
            intruder = distributed.Client(attempt, security=security, timeout="20s")
        except Exception as exc:  # noqa: BLE001 - refused, however Dask words it
            seen["refused"].append(type(exc).__name__)
        else:
            intruder.close()
            seen["refused"].append(None)
    # the HTTP servers Dask starts even without a dashboard: no route answers
    ports = [info["services"]["dashboard"]] + [w["services"]["dashboard"]
                                               for w in info["workers"].values()]
    seen["http"] = [refused_over_http(port, route) for port in ports
                    for route in ("/json/identity.json", "/health", "/info/main/workers.html")]
    return seen


def check_held(seen):
    assert seen["address"].startswith("tls://127.0.0.1:")
    assert None not in seen["refused"] and len(seen["refused"]) == 2
    assert all(seen["http"]) and len(seen["http"]) == 6        # the scheduler's, the worker's
    assert seen["scratch_mode"] == (0o700, os.getuid())
    assert not os.path.exists(seen["scratch"])                 # removed after


def test_the_local_cluster_refuses_clients_without_its_credentials(tmp_path):
    """The short version of the next test: the cluster a study starts, attacked; and a
    tls:// address reached with credentials in Dask's configuration (docs/studies.md)."""
    import dask
    pytest.importorskip("distributed")
    pytest.importorskip("cryptography", reason="Dask's temporary TLS credentials need it")
    with cluster_module.local_cluster(1) as client:
        seen = attack(client)
        files = {}
        for key, pem in (("ca-file", client.security.tls_ca_file),
                         ("client.cert", client.security.tls_client_cert),
                         ("client.key", client.security.tls_client_key)):
            files[f"distributed.comm.tls.{key}"] = path = tmp_path / f"{key}.pem"
            path.write_text(pem)
        with dask.config.set({k: str(v) for k, v in files.items()}):
            with cluster_module.connect(client.scheduler.address) as by_address:
                assert by_address.run(os.getpid) == client.run(os.getpid)
    check_held(seen)


@pytest.mark.slow   # a cluster, and a worker importing blocksim to run members: ~12 s loaded
def test_a_running_studys_cluster_refuses_intruders_and_its_members_go_on(monkeypatch):
    pytest.importorskip("distributed")
    pytest.importorskip("cryptography", reason="Dask's temporary TLS credentials need it")
    seen = {}
    real = cluster_module.local_cluster

    @contextlib.contextmanager
    def attacked(workers):
        with real(workers) as client:
            seen.update(attack(client))
            yield client

    monkeypatch.setattr(cluster_module, "local_cluster", attacked)
    study = blocksim.sweep(SAMPLED, grid={"Ts": [0.25, ENDLESS, 0.125]}, metrics=METRICS,
                           workers=1, timeout=1.0, progress=False)
    check_held(seen)
    # the study itself, on the secured cluster: the endless member timed out, the others
    # completed with their exact values
    rows = study.table.to_dict("records")
    check_finished_member(rows[0])
    check_timed_out_member(rows[1], 1.0)
    check_finished_member(rows[2], 0.125)


# ---- item 7: a member's run is bounded ----------------------------------------------
def test_a_member_that_never_ends_times_out_with_its_partial_result(tmp_path):
    out = tmp_path / "study"
    study = blocksim.sweep(SAMPLED, grid={"Ts": [ENDLESS, 0.25]}, metrics=METRICS,
                           scheduler="synchronous", timeout=0.5, out=out, keep_traces=True,
                           progress=False)
    endless, finished = study.table.to_dict("records")
    check_timed_out_member(endless, 0.5)
    check_finished_member(finished)
    # the timed-out member's partial result: marked so, its rows the exact discretisation's
    partial = blocksim.Result.load(out / "traces" / f"{endless['member']}.npz")
    assert partial.meta["partial"] is True and partial.meta["error"] == endless["error"]
    # the message prints the time to 9 significant digits: the last row's time, so printed
    assert f"{partial.t[-1]:.9g}" == endless["error"].split("t = ")[1].split(" s")[0]
    assert 0.0 < partial.t[-1] < 5.0 and len(partial.t) >= 2
    n = np.round(partial.t / ENDLESS)
    # the rows at the sample hits (refine's rows inside a step are between them)
    hits = np.abs(partial.t - n * ENDLESS) <= 1e-9 * ENDLESS
    assert hits.sum() >= 2
    np.testing.assert_allclose(partial["y.out"][hits], sampled(ENDLESS, n[hits]), rtol=1e-6,
                               atol=1e-15)
    full = blocksim.Result.load(out / "traces" / f"{finished['member']}.npz")
    assert "partial" not in full.meta and full.t[-1] == 5.0


@pytest.mark.parametrize("mode", ["normal", "accelerated"])
def test_the_loop_ends_a_run_past_its_timeout_in_both_modes(mode):
    # rk4 at 1 µs over 1e9 s: 1e15 steps. In the accelerated mode the steps are native
    # segments; the loop checks the deadline between them.
    model = blocksim.load(MSD).compile()
    with pytest.raises(SimulationError) as err:
        blocksim.simulate(model, t_final=1e9, solver="rk4", dt=1e-6, timeout=0.2, mode=mode)
    partial = err.value.result
    t_end = partial.t[-1]
    assert str(err.value) == f"timed out after 0.2 s (wall clock) at t = {t_end:.9g} s"
    assert err.value.time == t_end and partial.meta["partial"] is True
    # the rows so far are the run's own: an uninterrupted run of the same mode that ends
    # at t_end gives them bit for bit, and the normal mode's over a first stretch (all of
    # them would be ~1e5 Python steps in the accelerated case)
    reference = blocksim.simulate(model, t_final=t_end, solver="rk4", dt=1e-6, mode=mode)
    np.testing.assert_array_equal(partial.t, reference.t)
    first = min(len(partial.t), 2001)
    normal = blocksim.simulate(model, t_final=partial.t[first - 1], solver="rk4", dt=1e-6)
    np.testing.assert_array_equal(partial.t[:first], normal.t)
    for name in ("x.out", "v.out"):
        np.testing.assert_array_equal(partial[name], reference[name])
        np.testing.assert_allclose(partial[name][:first], normal[name], rtol=1e-10,
                                   atol=1e-300)
    if mode == "accelerated":
        assert partial.stats["native_steps"] > 0


def test_the_timeout_option_from_each_entry_point(tmp_path, capsys):
    from blocksim.cli import _parser, main
    from blocksim.options import RunOptions
    from blocksim.study.command import settings
    from blocksim.study.study_file import read_study
    assert RunOptions().timeout is None                           # no limit by default
    message = "timeout (a wall-clock limit of the run, s) must be positive (inf: none), got "
    with pytest.raises(OptionError) as err:
        blocksim.simulate(blocksim.load(MSD), t_final=1.0, timeout=0)
    assert str(err.value) == message + "0"
    with pytest.raises(OptionError) as err:           # sweep checks it before any member
        blocksim.sweep(MSD, grid={"k": [1.0]}, metrics={"x": "max(x.out)"}, t_final=1.0,
                       timeout=-1.0, scheduler="synchronous", progress=False)
    assert str(err.value) == message + "-1.0"
    # a study file's timeout: and --member-timeout, which replaces it
    path = tmp_path / "s.yaml"
    path.write_text(f"diagram: {MSD}\ngrid: {{k: [1, 2]}}\nmetrics: {{x: max(x.out)}}\n"
                    "timeout: 30\n")
    assert read_study(path)["options"] == {"timeout": 30.0}
    args = _parser().parse_args(["sweep", str(path), "--member-timeout", "2.5"])
    assert settings(args)["options"] == {"timeout": 2.5}
    path.write_text(f"diagram: {MSD}\nmetrics: {{x: max(x.out)}}\ntimeout: never\n")
    with pytest.raises(DiagramFileError) as err:
        read_study(path)
    assert str(err.value) == f"{path}:3: {message}'never'"
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", MSD, "--metric", "x=max(x.out)", "--member-timeout", "0"])
    assert exit_.value.code == 2
    assert (f"argument --member-timeout: {message}0 (see blocksim sweep --help)\n"
            in capsys.readouterr().err)                # one line, not the usage
    # a diagram file's simulation: has no wall-clock limit (its runs are deterministic)
    diagram = tmp_path / "d.yaml"
    diagram.write_text(open(MSD).read().replace("simulation: {t_final: 100,",
                                                "simulation: {timeout: 5, t_final: 100,"))
    with pytest.raises(DiagramFileError) as err:
        blocksim.load(diagram)
    assert str(err.value).endswith(
        "'timeout' is no simulation setting of a file: a wall-clock limit is the caller's: "
        "simulate(timeout=...), or a study's 'timeout:' or 'blocksim sweep --member-timeout'")


# ---- item 9: --scheduler addresses --------------------------------------------------
@pytest.mark.parametrize("address, message", [
    ("localhost", "scheduler 'localhost' is no Dask scheduler address: give tcp://HOST:PORT "
                  "or tls://HOST:PORT (e.g. tcp://127.0.0.1:8786), or 'synchronous'"),
    ("bogus://x:1", "scheduler 'bogus://x:1': unknown protocol 'bogus'; a Dask scheduler's "
                    "address is tcp://HOST:PORT or tls://HOST:PORT"),
    ("tcp://[::1", "scheduler 'tcp://[::1': expected HOST:PORT after 'tcp://' (a port "
                   "1-65535; an IPv6 host in brackets, [::1]:8786), got '[::1'"),
    ("tcp://127.0.0.1:99999", "scheduler 'tcp://127.0.0.1:99999': expected HOST:PORT after "
                              "'tcp://' (a port 1-65535; an IPv6 host in brackets, "
                              "[::1]:8786), got '127.0.0.1:99999'"),
    ("tls://127.0.0.1:8786", "scheduler 'tls://127.0.0.1:8786': a TLS scheduler needs this "
                             "client's certificate and the cluster's CA in Dask's "
                             "configuration (distributed.comm.tls.ca-file, "
                             "distributed.comm.tls.client.cert and .key; see docs/studies.md)"),
])
def test_a_bad_scheduler_address_is_one_line(address, message, capsys):
    pytest.importorskip("distributed")
    with pytest.raises(StudyError) as err:
        blocksim.sweep(MSD, grid={"k": [1.0]}, metrics={"x": "max(x.out)"}, t_final=1.0,
                       scheduler=address, progress=False)
    assert str(err.value) == message
    from blocksim.cli import main
    assert main(["sweep", MSD, "--metric", "x=max(x.out)", "--grid", "k=1", "--t-final", "1",
                 "--scheduler", address, "--quiet"]) == 1
    assert capsys.readouterr().err == f"blocksim sweep: error: {message}\n"


def test_an_http_server_at_the_address_is_a_study_error_not_a_hang(monkeypatch):
    pytest.importorskip("distributed")
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0),
                                             http.server.SimpleHTTPRequestHandler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    monkeypatch.setattr(cluster_module, "CONNECT_TIMEOUT", 1.0)
    address = f"tcp://127.0.0.1:{server.server_port}"
    try:
        with pytest.raises(StudyError) as err:
            blocksim.sweep(MSD, grid={"k": [1.0]}, metrics={"x": "max(x.out)"}, t_final=1.0,
                           scheduler=address, progress=False)
    finally:
        server.shutdown()
        server.server_close()
    assert str(err.value) == (f"cannot reach the Dask scheduler at {address}: no Dask "
                              f"handshake within 1 s (is a Dask scheduler listening there?)")
