"""The numpy dtypes and struct formats against the C compiler's own view of
protocol/fovea_protocol.h: sizeof and offsetof of every field of every struct."""

import pathlib
import shutil
import subprocess

import pytest

import fovea.protocol as P
from fovea.names import fnv1a64, shm_name

ROOT = pathlib.Path(__file__).resolve().parents[2]
LAYOUTS = [P.RECORD_HEADER, P.EYE, P.GAZE_SAMPLE, P.GAZE3D, P.HEAD_POSE, P.EVENT, P.METRICS,
           P.DEVICE_STATUS, P.STREAM_DESC, P.SHM_HEADER, P.DGRAM_HEADER, P.SUBSCRIBE_BODY, P.ACK_BODY]


@pytest.fixture(scope="module")
def c_layout(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    if not cc:
        pytest.skip("no C compiler on PATH: cannot compare with the C layout")
    lines = ['#include <stdio.h>', '#include <stddef.h>', '#include "fovea_protocol.h"',
             '#include "fovea_names.h"', "int main(void) {"]
    for lay in LAYOUTS:
        lines.append(f'printf("{lay.name} sizeof %zu\\n", sizeof({lay.name}));')
        for f in lay.fields:
            lines.append(f'printf("{lay.name} {f.name} %zu\\n", offsetof({lay.name}, {f.name}));')
    lines.append('char n[FOVEA_SHM_NAME_MAX]; fovea_shm_name("/run/user/1000/fovea/", n);')
    lines.append('printf("shm_name %s\\n", n);')
    lines.append('printf("fnv %llu\\n", (unsigned long long)fovea_fnv1a64("/tmp/f\\xc3\\xa9"));')
    lines.append("return 0; }")
    d = tmp_path_factory.mktemp("layout")
    src = d / "layout.c"
    src.write_text("\n".join(lines))
    exe = d / "layout"
    subprocess.run([cc, "-std=c11", "-I", str(ROOT / "protocol"), str(src), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    table = {}
    for line in out.splitlines():
        parts = line.split(" ")
        table[tuple(parts[:-1])] = parts[-1]
    return table


@pytest.mark.parametrize("lay", LAYOUTS, ids=[lay.name for lay in LAYOUTS])
def test_layout_matches_c(c_layout, lay):
    assert int(c_layout[(lay.name, "sizeof")]) == lay.dtype.itemsize == lay.size
    for f in lay.fields:
        assert int(c_layout[(lay.name, f.name)]) == lay.offset(f.name), f"{lay.name}.{f.name}"


def test_names_match_c(c_layout):
    assert c_layout[("shm_name",)] == shm_name("/run/user/1000/fovea/")
    assert int(c_layout[("fnv",)]) == fnv1a64("/tmp/f\u00e9")


def test_shm_name_example_of_the_protocol_doc():
    assert shm_name("/run/fovea") == shm_name("/run/fovea/") == "/fovea.853fab3266d52191"
