"""The record schema (mogx/rollout/record.py): docs/dataset.md lists its fields; columns are checked against it."""

from pathlib import Path

import numpy as np
import pytest

from mogx.rollout import record

DOCS = Path(__file__).resolve().parents[1] / "docs" / "dataset.md"


def _docs_rows() -> dict:
    """{field: (shape, dtype, unit)} from the first table of docs/dataset.md (a row may name several fields)."""
    text = DOCS.read_text().split("## Labels")[0]
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or cells[0] in ("field", "---"):
            continue
        for name in cells[0].split(","):
            rows[name.strip()] = tuple(cells[1:4])
    return rows


def _expected(field: record.Field) -> tuple:
    return " x ".join(["N", *map(str, field.shape)]), field.dtype, field.unit


def test_docs_list_exactly_the_record_fields_with_their_shapes_dtypes_and_units():
    docs = _docs_rows()
    assert sorted(docs) == sorted(record.NAMES)
    for field in record.FIELDS:
        shape, dtype, unit = _expected(field)
        assert docs[field.name] == (shape, dtype, unit), (
            f"docs/dataset.md should have: | {field.name} | {shape} | {dtype} | {unit} | {field.meaning} |")


def test_columns_refuse_a_missing_extra_or_misshapen_field():
    rows = record.blank_columns(3, n_objects=4)
    assert record.columns(4, record.ENGINE_FIELDS, rows)["held_mask"].shape == (3, 4)
    with pytest.raises(ValueError, match="missing field.s. tactile"):
        record.columns(4, record.ENGINE_FIELDS, {k: v for k, v in rows.items() if k != "tactile"})
    with pytest.raises(ValueError, match="extra field.s. force"):
        record.columns(4, record.ENGINE_FIELDS, {**rows, "force": np.zeros(3)})
    with pytest.raises(ValueError, match=r"held_mask has shape \(5,\)"):
        record.columns(4, record.ENGINE_FIELDS, {**rows, "held_mask": np.zeros((3, 5), bool)})
    with pytest.raises(ValueError, match="x_m is float64, the schema says float32"):
        record.columns(4, record.ENGINE_FIELDS, {**rows, "x_m": np.zeros(3)})


def test_layouts_name_the_joints_and_a_diverged_grasp_is_blank():
    assert list(record.index("joint_angles", "bh_j12", "bh_j22", "bh_j32")) == [2, 3, 4]
    blank = record.blank_outcome(5)
    assert set(blank) == set(record.OUTCOME_FIELDS)
    assert np.isnan(blank["tactile"]).all() and blank["held_mask"].shape == (5,) and not blank["success"]


@pytest.mark.parametrize("version", [1, 2])
def test_an_older_data_set_opens_with_its_contact_bits_as_parts(tmp_path, version):
    """Versions 1 and 2 (the BarrettHand, before hands were data) held contact_parts as uint16 bits,
    bit p for part p; version 1 lacks the forces."""
    import json

    import h5py

    import mogx.dataset
    from mogx.models.hands.barrett import BARRETT

    names = record.names_of_version(version)
    assert ("hand_force_n" in names) == (version == 2) and record.SCHEMA_VERSION == 3
    palm, f2_tip = BARRETT.part_names.index("palm"), BARRETT.part_names.index("f2_tip")
    assert (palm, f2_tip) == (0, 7)  # the bits docs/dataset.md gave: palm, then 4 a finger
    with h5py.File(tmp_path / "grasps.h5", "w") as f:
        for name, column in record.blank_columns(3, 4, [n for n in names if n in record.ENGINE_FIELDS]).items():
            f[name] = column
        bits = np.zeros((3, 4), np.uint16)
        bits[1, 2] = (1 << palm) | (1 << f2_tip)
        del f["contact_parts"]
        f["contact_parts"] = bits
        f["object"], f["size"] = np.array([b"sphere"] * 3, "S24"), np.array([b"large"] * 3, "S8")
        f.attrs.update(schema_version=version, config=json.dumps({"n_objects": 4}))
    ds = mogx.dataset.open(tmp_path)
    assert ds.version == version and ("hand_force_n" in ds.fields) == (version == 2) and len(ds) == 3
    parts = ds["contact_parts"]
    assert parts.shape == (3, 4, 14) and parts.dtype == bool
    assert [BARRETT.part_names[p] for p in np.flatnonzero(parts[1, 2])] == ["palm", "f2_tip"]
    assert parts.sum() == 2 and (ds.read("contact_parts", [1])[0] == parts[1]).all()
