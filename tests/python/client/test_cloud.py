"""Client.transform_cloud: a file through TransformCloud; bad input names the client's file."""

import grpc
import numpy as np
import pytest

import vkrot


def test_xyz_file_is_transformed(unix_client, tmp_path):
    path = tmp_path / "in.xyz"
    path.write_text("1 0 0\n0 2 0\n0 0 3\n")
    out = unix_client.transform_cloud(path, vkrot.Pose(axis=[0, 0, 1], angle=np.pi / 2, translation=[1, 0, 0]))
    got = np.array([[float(v) for v in line.split()] for line in out.decode().splitlines()
                    if line.strip() and not line.startswith("#")])
    np.testing.assert_allclose(got, [[1, 1, 0], [-1, 0, 0], [1, 0, 3]], atol=1e-5)


def test_corrupt_ply_names_the_file_and_byte_offset(unix_client, tmp_path):
    header = (b"ply\nformat binary_little_endian 1.0\nelement vertex 10\n"
              b"property float x\nproperty float y\nproperty float z\nend_header\n")
    path = tmp_path / "frame 7.ply"
    path.write_bytes(header + bytes(66))  # 10 records declared, 5.5 there
    with pytest.raises(vkrot.ServiceError) as e:
        unix_client.transform_cloud(path, vkrot.Pose())
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT, e.value
    assert e.value.message.startswith(f"{path}: byte offset {len(header) + 66}: "), e.value.message
