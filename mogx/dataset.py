"""Read access to a mogx data set (DIR/grasps.h5): lazy, filterable, no pickle.

    ds = mogx.dataset.open("runs/demo")
    ds.fields                      # column names
    ds["held_count"]               # a whole column (numpy)
    rows = ds.select(object="sphere", size="large")
    ds.row(rows[0])                # one grasp as a dict
"""

import json
from pathlib import Path

import h5py
import numpy as np

SCHEMA_VERSION = 1
FILE_NAME = "grasps.h5"


class Dataset:
    def __init__(self, path):
        path = Path(path)
        if path.is_dir():
            path = path / FILE_NAME
        if not path.exists():
            raise FileNotFoundError(f"no mogx data set at {path}")
        try:
            self._file = h5py.File(path, "r")
        except OSError as error:
            raise ValueError(f"{path} is not an HDF5 file: {error}") from None
        version = self._file.attrs.get("schema_version")
        if version is None:
            self._file.close()
            raise ValueError(f"{path} is not a mogx data set (no schema_version attribute)")
        if int(version) != SCHEMA_VERSION:
            self._file.close()
            raise ValueError(f"{path} has schema version {int(version)}; this mogx reads version {SCHEMA_VERSION}")
        self.path = path
        self.attrs = dict(self._file.attrs)
        self.config = json.loads(self.attrs["config"])

    @property
    def fields(self) -> list[str]:
        return sorted(k for k in self._file.keys() if isinstance(self._file[k], h5py.Dataset))

    def __len__(self) -> int:
        return int(self._file["grasp_id"].shape[0])

    def __getitem__(self, field: str) -> np.ndarray:
        if field not in self._file:
            raise KeyError(f"no field {field!r}; fields: {', '.join(self.fields)}")
        values = self._file[field][()]
        return values.astype(str) if values.dtype.kind == "S" else values

    def select(self, object: str | None = None, size: str | None = None) -> np.ndarray:
        """Row indices of the grasps of one object kind and/or size."""
        mask = np.ones(len(self), bool)
        if object is not None:
            mask &= self["object"] == object
        if size is not None:
            mask &= self["size"] == size
        return np.flatnonzero(mask)

    def row(self, i: int) -> dict:
        """One grasp as a dict of its fields."""
        out = {}
        for field in self.fields:
            value = self._file[field][int(i)]
            out[field] = value.decode() if isinstance(value, bytes) else value
        return out

    def model_xml(self, kind: str, size: str) -> str:
        return self._file["models"][f"{kind}_{size}"][()].decode()

    def close(self):
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def open(path) -> Dataset:  # noqa: A001  (mirrors h5py.File / builtins.open)
    return Dataset(path)
