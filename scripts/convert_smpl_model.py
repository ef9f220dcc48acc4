#!/usr/bin/env python3
"""Convert an official SMPL model pickle (basicModel_*.pkl / SMPL_*.pkl) into garment_prediction's HDF5 body
model format (SMPL's own array names; see include/garment_prediction/core/body/body_model.h).

Uses only Debian's python3-numpy and python3-h5py: the chumpy arrays and the scipy sparse J_regressor inside
SMPL's pickles are unpickled into small stand-in classes, so neither chumpy nor scipy is needed.

    scripts/convert_smpl_model.py SMPL_NEUTRAL.pkl models/smpl_neutral.h5
"""
import argparse
import os
import pickle
import sys

import h5py
import numpy as np


class _Chumpy:
    """Stand-in for chumpy.Ch: keeps the pickled state; the array is its 'x'."""

    def __init__(self, *args, **kwargs):
        self.state = {}

    def __setstate__(self, state):
        self.state = state if isinstance(state, dict) else {"x": state}

    def array(self):
        if "x" not in self.state:
            raise ValueError("chumpy object without an 'x' array")
        return np.asarray(self.state["x"])


class _Sparse:
    """Stand-in for scipy.sparse csc/csr matrices: rebuilt densely from data, indices, indptr and shape."""

    def __init__(self, *args, **kwargs):
        self.state = {}

    def __setstate__(self, state):
        self.state = state

    def array(self):
        s = self.state
        shape = tuple(s.get("_shape", s.get("shape")))
        data, indices, indptr = np.asarray(s["data"]), np.asarray(s["indices"]), np.asarray(s["indptr"])
        fmt = s.get("format", "csc")
        if isinstance(fmt, bytes):
            fmt = fmt.decode()
        dense = np.zeros(shape, dtype=np.float64)
        outer = shape[1] if fmt == "csc" else shape[0]
        if len(indptr) != outer + 1:
            raise ValueError("sparse matrix: indptr has %d entries for %d %s" % (len(indptr), outer, "columns" if fmt == "csc" else "rows"))
        for o in range(outer):
            for k in range(indptr[o], indptr[o + 1]):
                if fmt == "csc":
                    dense[indices[k], o] = data[k]
                else:
                    dense[o, indices[k]] = data[k]
        return dense


class _Unpickler(pickle.Unpickler):
    def find_class(self, module, name):
        if module.startswith("chumpy"):
            return _Chumpy
        if module.startswith("scipy.sparse"):
            return _Sparse
        return super().find_class(module, name)


def _array(obj, name):
    if isinstance(obj, (_Chumpy, _Sparse)):
        return obj.array()
    if obj is None:
        raise ValueError("'%s' is missing" % name)
    return np.asarray(obj)


def convert(src, dst):
    with open(src, "rb") as f:
        model = _Unpickler(f, encoding="latin1").load()
    if not isinstance(model, dict):
        raise ValueError("%s: not a SMPL model (expected a dict)" % src)
    out = {}
    for name in ("v_template", "f", "J_regressor", "weights", "posedirs", "shapedirs", "kintree_table"):
        if name not in model:
            raise ValueError("%s: '%s' is missing" % (src, name))
        out[name] = _array(model[name], name)
    V = out["v_template"].shape[0]
    expected = {"v_template": (V, 3), "J_regressor": (24, V), "weights": (V, 24), "posedirs": (V, 3, 207),
                "kintree_table": (2, 24)}
    for name, shape in expected.items():
        if out[name].shape != shape:
            raise ValueError("%s: '%s' has shape %s, expected %s" % (src, name, out[name].shape, shape))
    if out["f"].ndim != 2 or out["f"].shape[1] != 3:
        raise ValueError("%s: 'f' has shape %s, expected (F, 3)" % (src, out["f"].shape))
    if out["shapedirs"].ndim != 3 or out["shapedirs"].shape[:2] != (V, 3) or out["shapedirs"].shape[2] < 10:
        raise ValueError("%s: 'shapedirs' has shape %s, expected (%d, 3, >=10)" % (src, out["shapedirs"].shape, V))
    parents = out["kintree_table"][0].astype(np.int64)
    parents[(parents < 0) | (parents >= 24)] = -1  # SMPL stores the root's parent as 2^32 - 1
    tmp = dst + ".tmp-%d" % os.getpid()
    try:
        with h5py.File(tmp, "w", libver=("v108", "latest")) as h5:
            h5["v_template"] = out["v_template"].astype(np.float64)
            h5["f"] = out["f"].astype(np.int32)
            h5["J_regressor"] = out["J_regressor"].astype(np.float64)
            h5["weights"] = out["weights"].astype(np.float64)
            h5["posedirs"] = out["posedirs"].astype(np.float64)
            h5["shapedirs"] = out["shapedirs"][:, :, :10].astype(np.float64)
            h5["kintree_table"] = np.stack([parents, np.arange(24)]).astype(np.int32)
            h5.attrs["format"] = "garment_prediction body model (SMPL array names)"
            h5.attrs["source"] = os.path.basename(src)
        os.replace(tmp, dst)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return V, out["f"].shape[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pickle", help="official SMPL model .pkl")
    parser.add_argument("out", help="output .h5")
    args = parser.parse_args()
    try:
        V, F = convert(args.pickle, args.out)
    except (OSError, ValueError, KeyError, pickle.UnpicklingError, EOFError) as e:
        print("convert_smpl_model: error: %s" % e, file=sys.stderr)
        return 1
    print("%s: %d vertices, %d faces" % (args.out, V, F))
    return 0


if __name__ == "__main__":
    sys.exit(main())
