"""TLS from Python: a server with --tls-cert/--tls-key (a certificate made here with openssl,
for 127.0.0.1) answers a client that trusts it; a plaintext client does not get through; with
--tls-client-ca the client must present a certificate signed by that CA (mutual TLS)."""

import subprocess

import grpc
import pytest

import quat_reference as ref
import vkrot
from conftest import ServerProcess
from test_client import assert_points, cloud


def openssl(*args, cwd):
    subprocess.run(["openssl", *args], cwd=cwd, check=True, capture_output=True, timeout=30)


@pytest.fixture(scope="module")
def pki(tmp_path_factory):
    """A CA, a server certificate for IP 127.0.0.1 and a client certificate, both signed by it."""
    d = tmp_path_factory.mktemp("pki")
    ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    openssl("req", "-x509", *ec, "-keyout", "ca.key", "-out", "ca.pem", "-days", "2",
            "-subj", "/CN=vkrot test CA", cwd=d)
    for name, ext in [("server", "subjectAltName=IP:127.0.0.1"), ("client", "extendedKeyUsage=clientAuth")]:
        openssl("req", *ec, "-keyout", f"{name}.key", "-out", f"{name}.csr", "-subj", f"/CN=vkrot {name}", cwd=d)
        (d / f"{name}.ext").write_text(ext + "\n")
        openssl("x509", "-req", "-in", f"{name}.csr", "-CA", "ca.pem", "-CAkey", "ca.key",
                "-CAcreateserial", "-days", "2", "-extfile", f"{name}.ext", "-out", f"{name}.pem", cwd=d)
    return d


def rotate_checked(client):
    points = cloud(1000, 41)
    q = ref.normalize([0.1, 0.2, 0.3, 0.9])
    assert_points(client.rotate(points, quaternion=q, order="xyzw"), ref.apply(ref.quat_matrix(q), points), points)


def test_tls(pki):
    server = ServerProcess("--tls-cert", str(pki / "server.pem"), "--tls-key", str(pki / "server.key"))
    try:
        with vkrot.Client(server.tcp, timeout=30, tls_ca=pki / "ca.pem") as c:
            rotate_checked(c)
        with vkrot.Client(server.tcp, timeout=5) as plain:
            with pytest.raises(vkrot.ServiceError) as e:
                plain.ping()
            assert e.value.code == grpc.StatusCode.UNAVAILABLE
    finally:
        server.check_stopped_cleanly()


def test_mutual_tls(pki):
    server = ServerProcess("--tls-cert", str(pki / "server.pem"), "--tls-key", str(pki / "server.key"),
                           "--tls-client-ca", str(pki / "ca.pem"))
    try:
        with vkrot.Client(server.tcp, timeout=30, tls_ca=pki / "ca.pem", tls_cert=pki / "client.pem",
                          tls_key=pki / "client.key") as c:
            rotate_checked(c)
        with vkrot.Client(server.tcp, timeout=5, tls_ca=pki / "ca.pem") as anonymous:
            with pytest.raises(vkrot.ServiceError) as e:
                anonymous.ping()
            assert e.value.code == grpc.StatusCode.UNAVAILABLE
    finally:
        server.check_stopped_cleanly()
