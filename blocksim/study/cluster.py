"""Where a study's members run: a private local Dask cluster, or a scheduler by address.

The local cluster is the study owner's alone: Dask's TLS with credentials made for it in
memory (`Security.temporary()`), so a client without them is refused (another local
user could otherwise connect and run code in the workers as the owner); no HTTP routes on
the scheduler or the workers (Dask serves its JSON and health routes even without a
dashboard); and scratch space in a private temporary folder (0700), removed after.

A scheduler by address is checked for its form first, then reached and asked who it is
under one deadline (`CONNECT_TIMEOUT`): Dask's own connect timeout does not cover the
handshake, so a server that accepts and never answers as Dask would hang the study.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import re
import shutil
import tempfile
import threading

from .members import StudyError

CONNECT_TIMEOUT = 20.0      # s: reaching a scheduler by address, handshake included
SCHEMES = ("tcp", "tls")
_HOST_PORT = re.compile(r"(\[[0-9A-Za-z:.%]+\]|[A-Za-z0-9._-]+):([0-9]{1,5})")
_NO_HTTP = {"distributed.scheduler.http.routes": [], "distributed.worker.http.routes": []}


@contextlib.contextmanager
def local_cluster(workers: int | None):
    """A Client of a new LocalCluster of `workers` processes on 127.0.0.1 (default: the
    cores), secured as the module says; closed, and its scratch folder removed, after."""
    import dask
    from distributed import Client, LocalCluster
    scratch = tempfile.mkdtemp(prefix="blocksim-study-")   # mode 0700
    cluster = client = None
    try:
        with dask.config.set(_NO_HTTP):   # the nannies pass it on to their workers
            try:
                cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1,
                                       threads_per_worker=1, processes=True, host="127.0.0.1",
                                       security=_temporary_security(),
                                       dashboard_address="127.0.0.1:0",   # not 8787: no clash
                                       scheduler_kwargs={"dashboard": False},
                                       local_directory=scratch, silence_logs=logging.CRITICAL)
            except RuntimeError as exc:
                raise StudyError(
                    f"the local Dask workers did not start ({exc}). Worker processes import "
                    f"the main script again: in a script, call sweep() under "
                    f"`if __name__ == \"__main__\":`") from None
            client = Client(cluster)
        yield client
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        shutil.rmtree(scratch, ignore_errors=True)


def _temporary_security():
    from distributed import Security
    try:
        return Security.temporary()
    except ImportError:
        raise StudyError("a study's local cluster is secured with Dask's TLS, which needs "
                         "the 'cryptography' package: pip install 'blocksim[study]'") from None


def check_address(address: str):
    """The Security to reach `address` with, or a StudyError saying what is wrong with
    its form (tcp://HOST:PORT or tls://HOST:PORT; tls needs credentials in Dask's config)."""
    scheme, sep, loc = address.partition("://")
    if not sep:
        raise StudyError(f"scheduler {address!r} is no Dask scheduler address: give "
                         f"tcp://HOST:PORT or tls://HOST:PORT (e.g. tcp://127.0.0.1:8786), "
                         f"or 'synchronous'")
    if scheme not in SCHEMES:
        raise StudyError(f"scheduler {address!r}: unknown protocol {scheme!r}; a Dask "
                         f"scheduler's address is tcp://HOST:PORT or tls://HOST:PORT")
    match = _HOST_PORT.fullmatch(loc)
    if match is None or not 0 < int(match[2]) < 65536:
        raise StudyError(f"scheduler {address!r}: expected HOST:PORT after '{scheme}://' "
                         f"(a port 1-65535; an IPv6 host in brackets, [::1]:8786), got {loc!r}")
    from distributed import Security
    try:
        security = Security()           # Dask's configuration: distributed.comm.tls.*
    except (OSError, ValueError) as exc:
        raise StudyError(f"scheduler {address!r}: Dask's TLS configuration: {exc}") from None
    if scheme == "tls" and not (security.tls_client_cert and security.tls_ca_file):
        raise StudyError(f"scheduler {address!r}: a TLS scheduler needs this client's "
                         f"certificate and the cluster's CA in Dask's configuration "
                         f"(distributed.comm.tls.ca-file, distributed.comm.tls.client.cert "
                         f"and .key; see docs/studies.md)")
    return security


def connect(address: str):
    """A Client of the scheduler at `address`, or one StudyError line: a bad form, nothing
    there, or something there that is not a Dask scheduler (within CONNECT_TIMEOUT)."""
    security = check_address(address)
    timeout = CONNECT_TIMEOUT
    found = _ask_identity(address, security, timeout)
    if found != "Scheduler":
        raise StudyError(f"{address} is a Dask {found}, not a scheduler")
    from distributed import Client
    try:
        return Client(address, security=security, timeout=f"{timeout}s")
    except Exception as exc:  # noqa: BLE001 - whatever Dask raises: one line
        reason = str(exc).strip().splitlines()
        raise StudyError(f"cannot reach the Dask scheduler at {address}: "
                         f"{reason[0] if reason else type(exc).__name__}") from None


def _ask_identity(address, security, timeout) -> str:
    """The type ('Scheduler', 'Worker', ...) the server at `address` says it is: connect,
    Dask's handshake and one request, all within `timeout` s, in a thread of its own (so
    a caller's running event loop, e.g. Jupyter's, is no obstacle)."""
    from distributed.comm import connect as dask_connect

    async def ask():
        comm = await dask_connect(address, timeout=timeout,
                                  **security.get_connection_args("client"))
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    outcome = {}

    def run():
        try:
            outcome["reply"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except BaseException as exc:  # noqa: BLE001 - reported below, in one line
            outcome["error"] = exc
    thread = threading.Thread(target=run, name="blocksim-scheduler-probe", daemon=True)
    thread.start()
    thread.join(timeout + 5.0)     # wait_for ends it by then; a stuck name lookup may not
    reply, error = outcome.get("reply"), outcome.get("error")
    if isinstance(error, (TimeoutError, asyncio.TimeoutError)) or thread.is_alive():
        raise StudyError(f"cannot reach the Dask scheduler at {address}: no Dask handshake "
                         f"within {timeout:g} s (is a Dask scheduler listening there?)")
    if error is not None:
        reason = str(error).strip().splitlines()
        raise StudyError(f"cannot reach the Dask scheduler at {address}: "
                         f"{reason[0] if reason else type(error).__name__}")
    if not isinstance(reply, dict) or not isinstance(reply.get("type"), str):
        raise StudyError(f"the server at {address} did not answer as a Dask scheduler")
    return reply["type"]
