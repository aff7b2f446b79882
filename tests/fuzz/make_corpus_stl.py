#!/usr/bin/env python3
"""Write the seed corpus of the STL fuzz target, tests/fuzz/corpus/fuzz_stl/.

Small valid files of both formats and the variants the reader must accept
(upper case, CRLF, a "solid" header on a binary file, several solids, NaN
normals, degenerate and non-manifold meshes), and broken files for each
error it must report. Every file is under 4 kB. Run it again after editing;
the output is deterministic.
"""
import os
import struct

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "fuzz_stl")

TET = [
    ((0, 0, -1), [(0, 0, 0), (0, 1, 0), (1, 0, 0)]),
    ((0, -1, 0), [(0, 0, 0), (1, 0, 0), (0, 0, 1)]),
    ((-1, 0, 0), [(0, 0, 0), (0, 0, 1), (0, 1, 0)]),
    ((1, 1, 1), [(1, 0, 0), (0, 1, 0), (0, 0, 1)]),
]

BOX_TRI = [(0, 2, 3), (0, 3, 1), (4, 5, 7), (4, 7, 6), (0, 1, 5), (0, 5, 4),
           (2, 6, 7), (2, 7, 3), (0, 4, 6), (0, 6, 2), (1, 3, 7), (1, 7, 5)]


def box(lo=(0, 0, 0), hi=(1, 1, 1)):
    c = [(hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1],
          hi[2] if i & 4 else lo[2]) for i in range(8)]
    return [((0, 0, 0), [c[a], c[b], c[d]]) for a, b, d in BOX_TRI]


def ascii(facets, name="x", nl="\n", upper=False):
    lines = ["solid " + name]
    for n, vs in facets:
        lines.append("facet normal %s %s %s" % n)
        lines.append(" outer loop")
        for v in vs:
            lines.append("  vertex %r %r %r" % tuple(float(x) for x in v))
        lines.append(" endloop")
        lines.append("endfacet")
    lines.append("endsolid " + name)
    text = nl.join(lines) + nl
    if upper:
        text = text.upper().replace("NAN", "nan")
    return text.encode()


def binary(facets, header=b"fruitcool corpus", count=None):
    out = header.ljust(80, b"\0")[:80]
    out += struct.pack("<I", len(facets) if count is None else count)
    for n, vs in facets:
        out += struct.pack("<3f", *n)
        for v in vs:
            out += struct.pack("<3f", *v)
        out += b"\0\0"
    return out


def main():
    os.makedirs(OUT, exist_ok=True)
    files = {
        # valid
        "tet_ascii.stl": ascii(TET, "tet"),
        "tet_binary.stl": binary(TET),
        "box_binary.stl": binary(box()),
        "box_ascii_crlf_upper.stl": ascii(box(), "BOX", "\r\n", True),
        "box_solid_header.stl": binary(box(), b"solid but binary"),
        "two_solids.stl": ascii(TET, "a") + ascii(box((2, 0, 0), (3, 1, 1)), "b"),
        "nan_normal.stl": ascii([((float("nan"),) * 3, TET[0][1])] + TET[1:]),
        "degenerate.stl": binary(TET + [((0, 0, 0), [(0, 0, 0), (1, 0, 0), (2, 0, 0)]),
                                        ((0, 0, 0), [(5, 5, 5)] * 3)]),
        "open_box.stl": binary(box()[:-1]),
        "edge_pair.stl": binary(box() + box((1, 1, 0), (2, 2, 1))),
        "one_line.stl": b"solid s facet normal 0 0 1 outer loop vertex 0 0 0 "
                        b"vertex 1 0 0 vertex 0 1 0 endloop endfacet endsolid s",
        # broken
        "empty.stl": b"",
        "blank.stl": b" \n\t\r\n",
        "short_binary.stl": binary(TET)[:60],
        "truncated_binary.stl": binary(box())[:-7],
        "count_mismatch.stl": binary(box(), count=13),
        "huge_count.stl": binary(TET, count=0xFFFFFFFF),
        "zero_count.stl": binary([], count=0),
        "nan_binary.stl": binary([((0, 0, 1), [(float("nan"), 0, 0), (1, 0, 0), (0, 1, 0)])]),
        "inf_binary.stl": binary([((0, 0, 1), [(0, float("inf"), 0), (1, 0, 0), (0, 1, 0)])]),
        "bad_keyword.stl": ascii(TET).replace(b"endloop", b"endlop", 1),
        "bad_number.stl": ascii(TET).replace(b"vertex 0.0 1.0", b"vertex 0.0.0 1.0", 1),
        "nan_vertex.stl": ascii(TET).replace(b"vertex 0.0 1.0", b"vertex nan 1.0", 1),
        "overflow_vertex.stl": ascii(TET).replace(b"vertex 0.0 1.0", b"vertex 1e999 1.0", 1),
        "truncated_ascii.stl": ascii(TET)[:300],
        "missing_endsolid.stl": ascii(TET).rsplit(b"endsolid", 1)[0],
        "trailing_garbage.stl": ascii(TET) + b"garbage\n",
        "no_facets.stl": b"solid nothing\nendsolid nothing\n",
        "not_stl.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        "control_bytes.stl": ascii(TET).replace(b"outer", b"out\x01r", 1),
    }
    for name, data in sorted(files.items()):
        assert len(data) < 4096, name
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    print("wrote %d files to %s" % (len(files), OUT))


if __name__ == "__main__":
    main()
