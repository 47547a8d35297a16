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
           P.DEVICE_STATUS, P.STREAM_DESC, P.SHM_HEADER, P.DGRAM_HEADER, P.SUBSCRIBE_BODY, P.ACK_BODY,
           P.STREAMS_BODY, P.STREAM_ENTRY]
FIT_LENGTHS = [0, 63, 64, 111, 112, 1199, 1200, 1500]  # request lengths around the entry boundaries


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
    for n in FIT_LENGTHS:
        lines.append(f'printf("streams_fit {n} %u\\n", (unsigned)FOVEA_STREAMS_FIT((size_t){n}));')
    lines.append('printf("streams_per_dgram %u\\n", (unsigned)FOVEA_STREAMS_PER_DGRAM);')
    lines.append('printf("dgram_kinds %d %d\\n", FOVEA_DGRAM_STREAMS_REQUEST, FOVEA_DGRAM_STREAMS_REPLY);')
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


def test_streams_paging_matches_c(c_layout):
    for n in FIT_LENGTHS:
        assert int(c_layout[("streams_fit", str(n))]) == P.streams_fit(n), n
    assert int(c_layout[("streams_per_dgram",)]) == P.STREAMS_PER_DGRAM == 23
    assert c_layout[("dgram_kinds", str(P.DGRAM_STREAMS_REQUEST))] == str(P.DGRAM_STREAMS_REPLY)
    assert (P.DGRAM_STREAMS_REQUEST, P.DGRAM_STREAMS_REPLY) == (10, 11)
    assert P.streams_request_len(P.STREAMS_PER_DGRAM) <= P.DGRAM_MAX < P.streams_request_len(P.STREAMS_PER_DGRAM + 1)


def test_names_match_c(c_layout):
    assert c_layout[("shm_name",)] == shm_name("/run/user/1000/fovea/")
    assert int(c_layout[("fnv",)]) == fnv1a64("/tmp/f\u00e9")


def test_shm_name_example_of_the_protocol_doc():
    assert shm_name("/run/fovea") == shm_name("/run/fovea/") == "/fovea.853fab3266d52191"
