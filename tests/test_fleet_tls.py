"""The venue's broker config: TLS with our own CA, passwords, the ACL; plain connections and
clients that do not trust the CA are refused."""

import getpass

import pytest

from flyingbelt.fleet.broker import BrokerProcess, free_port, write_broker
from flyingbelt.fleet.mqtt import connect, make_client
from flyingbelt.fleet.sim import grid_installation


def test_production_broker_speaks_tls_only(tmp_path):
    inst = grid_installation(2, tmp_path, 0)
    files = write_broker(inst, tmp_path / "broker", free_port(), production=True,
                         host="127.0.0.1", secrets_file=tmp_path / "secrets.toml",
                         bind="127.0.0.1", run_as=getpass.getuser())
    conf = files.config.read_text()
    for line in ("allow_anonymous false", "tls_version tlsv1.2", "persistence true",
                 "listener"):
        assert line in conf
    assert (tmp_path / "secrets.toml").stat().st_mode & 0o077 == 0
    assert files.users["viewer"] not in (files.directory / "passwd").read_text()  # hashed
    with BrokerProcess(files):
        url = f"mqtts://127.0.0.1:{files.port}"
        ok = make_client(url, "viewer", files.users["viewer"], cafile=str(files.tls["cafile"]))
        connect(ok)
        ok.disconnect()
        ok.loop_stop()
        plain = make_client(f"mqtt://127.0.0.1:{files.port}", "viewer", files.users["viewer"])
        with pytest.raises(ConnectionError):
            connect(plain, timeout_s=1)
        untrusting = make_client(url, "viewer", files.users["viewer"])  # system CAs only
        with pytest.raises((ConnectionError, OSError)):
            connect(untrusting, timeout_s=1)
        wrong = make_client(url, "viewer", "guess", cafile=str(files.tls["cafile"]))
        with pytest.raises(ConnectionError, match="refused"):
            connect(wrong, timeout_s=1)
