"""The numpy dtypes and struct formats against the C compiler's own view of
protocol/fovea_protocol.h and fovea_seat.h: for every Layout the Python
module defines, sizeof, and each field's offset, element type and extents."""

import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import fovea.protocol as P
from fovea.names import fnv1a64, shm_name

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIT_LENGTHS = [0, 63, 64, 111, 112, 1199, 1200, 1500]  # request lengths around the entry boundaries
# C element type of each Python scalar kind (char arrays are "S").
C_KINDS = {"uint8_t": "u1", "uint16_t": "u2", "uint32_t": "u4", "uint64_t": "u8", "int8_t": "i1",
           "int16_t": "i2", "int32_t": "i4", "int64_t": "i8", "float": "f4", "double": "f8", "char": "S"}


def all_layouts():
    """Every Layout the protocol module defines (and every one nested in
    them), so a layout added later cannot be left out of the comparison."""
    found = {}

    def add(lay):
        if lay.name not in found:
            found[lay.name] = lay
            for f in lay.fields:
                if isinstance(f.kind, P.Layout):
                    add(f.kind)

    for mod in (P, P.layout):
        for v in vars(mod).values():
            if isinstance(v, P.Layout):
                add(v)
    return sorted(found.values(), key=lambda lay: lay.name)


LAYOUTS = all_layouts()


def py_kind(f):
    if isinstance(f.kind, P.Layout):
        return f.kind.name
    return "S" if f.kind.startswith("S") else f.kind


def py_extents(f):
    """sizeof of the field, then of each sub-array, down to one element."""
    if isinstance(f.kind, P.Layout):
        sizes, dims = [f.kind.size], list(f.shape)
    elif f.kind.startswith("S"):  # a char array
        sizes, dims = [1], list(f.shape) + [int(f.kind[1:])]
    else:
        sizes, dims = [np.dtype(f.kind).itemsize], list(f.shape)
    for d in reversed(dims):
        sizes.insert(0, sizes[0] * d)
    return sizes


def c_program():
    kinds = ", ".join([f'{c}: "{k}"' for c, k in C_KINDS.items()] + [f'{lay.name}: "{lay.name}"' for lay in LAYOUTS])
    lines = ['#include <stdio.h>', '#include <stddef.h>', '#include "fovea_protocol.h"', '#include "fovea_seat.h"',
             '#include "fovea_names.h"', f'#define KIND(x) _Generic((x), {kinds}, default: "?")', "int main(void) {"]
    for lay in LAYOUTS:
        lines.append(f'printf("{lay.name} sizeof %zu\\n", sizeof({lay.name}));')
        for f in lay.fields:
            m = f"(({lay.name}*)0)->{f.name}"
            depth = len(py_extents(f)) - 1
            ext = " ".join(["%zu"] * (depth + 1))
            subs = ", ".join(f"sizeof({m}{'[0]' * i})" for i in range(depth + 1))
            lines.append(f'printf("{lay.name} {f.name} %zu\\n", offsetof({lay.name}, {f.name}));')
            lines.append(f'printf("{lay.name} {f.name} extents {ext}\\n", {subs});')
            lines.append(f'printf("{lay.name} {f.name} kind %s\\n", KIND({m}{"[0]" * depth}));')
    for n in FIT_LENGTHS:
        lines.append(f'printf("streams_fit {n} %u\\n", (unsigned)FOVEA_STREAMS_FIT((size_t){n}));')
    lines.append('printf("streams_per_dgram %u\\n", (unsigned)FOVEA_STREAMS_PER_DGRAM);')
    lines.append('printf("dgram_kinds %d %d\\n", FOVEA_DGRAM_STREAMS_REQUEST, FOVEA_DGRAM_STREAMS_REPLY);')
    lines.append('char n[FOVEA_SHM_NAME_MAX]; fovea_shm_name("/run/user/1000/fovea/", n);')
    lines.append('printf("shm_name %s\\n", n);')
    lines.append('printf("fnv %llu\\n", (unsigned long long)fovea_fnv1a64("/tmp/f\\xc3\\xa9"));')
    lines.append("return 0; }")
    return "\n".join(lines)


@pytest.fixture(scope="module")
def c_layout(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    if not cc:
        pytest.skip("no C compiler on PATH: cannot compare with the C layout")
    d = tmp_path_factory.mktemp("layout")
    src = d / "layout.c"
    src.write_text(c_program())
    exe = d / "layout"
    subprocess.run([cc, "-std=c11", "-Werror", "-I", str(ROOT / "protocol"), str(src), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    table = {}
    for line in out.splitlines():
        parts = line.split(" ")
        if len(parts) > 3 and parts[2] == "extents":
            table[tuple(parts[:3])] = [int(x) for x in parts[3:]]
        else:
            table[tuple(parts[:-1])] = parts[-1]
    return table


def test_every_layout_of_the_module_is_compared():
    names = {lay.name for lay in LAYOUTS}
    # The ones a reader writes or a 1.1 client sends: the reason this list is built, not typed.
    assert {"fovea_wait_counts", "fovea_subscribe_ext", "fovea_dgram_ext", "fovea_time_body",
            "fovea_gaze_prediction", "fovea_seat_state", "fovea_challenge_body", "fovea_cookie_body"} <= names
    assert len(names) >= 23, sorted(names)


@pytest.mark.parametrize("lay", LAYOUTS, ids=[lay.name for lay in LAYOUTS])
def test_layout_matches_c(c_layout, lay):
    """Same size, and each Python field is a C member at the same offset, of
    the same element type and array extents. Python's fields tile the struct
    (Layout refuses padding), so equal sizes then leave no C member out."""
    assert int(c_layout[(lay.name, "sizeof")]) == lay.dtype.itemsize == lay.size
    covered = 0
    for f in lay.fields:
        where = f"{lay.name}.{f.name}"
        assert int(c_layout[(lay.name, f.name)]) == lay.offset(f.name) == covered, f"{where}: offset"
        assert c_layout[(lay.name, f.name, "kind")] == py_kind(f), f"{where}: element type"
        assert c_layout[(lay.name, f.name, "extents")] == py_extents(f), f"{where}: sizeof of the member and its sub-arrays"
        covered += py_extents(f)[0]
    assert covered == lay.size, f"{lay.name}: the fields cover {covered} of {lay.size} bytes"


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
