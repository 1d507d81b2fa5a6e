#!/usr/bin/env python3
"""Writes proto/generated/rov_can_meta.h: frame ID, DLC and E2E data ID of every message of the
DBC as an X-macro, for the C side (cantools emits no DBC attributes and no message table).

Also refuses a DBC whose E2E signals are not where firmware/core/proto/e2e.c expects them
(profile 11: CRC in byte 0, counter in bits 8..11), so C and DBC cannot drift apart.

Usage: gen_can_meta.py DBC OUT_HEADER   (called by tools/gen_can_codec.sh)
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "hil_host"))

from cantools.database.can.c_source import camel_to_snake_case  # noqa: E402

from rovhil import protocol  # noqa: E402


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    db = protocol.load_database(argv[1])
    db_name = "rov_can"
    rows = []
    seen_ids: dict[int, str] = {}
    for msg in sorted(db.messages, key=lambda m: m.frame_id):
        data_id = protocol.e2e_data_id(msg)
        name = camel_to_snake_case(msg.name).upper()
        if data_id is None:
            rows.append((name, msg.frame_id, 0, msg.length, False))
            continue
        crc_byte, cnt_start, cnt_len = protocol.e2e_layout(msg)
        if (crc_byte, cnt_start, cnt_len) != (0, 8, 4) or msg.length < 2:
            raise SystemExit(f"{msg.name}: E2E layout must be CRC byte 0, counter bits 8..11")
        if data_id in seen_ids:
            raise SystemExit(f"{msg.name}: data ID {data_id:#06x} already used by {seen_ids[data_id]}")
        seen_ids[data_id] = msg.name
        rows.append((name, msg.frame_id, data_id, msg.length, True))
    lines = [
        "/**",
        " * @file rov_can_meta.h",
        " * @brief Message table of the DBC: frame ID, DLC, E2E data ID (DBC attribute E2EDataID).",
        " *",
        " * Generated from rov_can.dbc by tools/gen_can_codec.sh (tools/gen_can_meta.py); do not edit.",
        " * Layout of every E2E message (checked by the generator): CRC byte 0, counter bits 8..11.",
        " */",
        "#ifndef ROV_CAN_META_H",
        "#define ROV_CAN_META_H",
        "",
        f"#define ROV_CAN_MESSAGE_COUNT ({len(rows)}u)",
        f"#define ROV_CAN_E2E_MESSAGE_COUNT ({sum(1 for r in rows if r[4])}u)",
        "",
    ]
    for name, _fid, did, _dlc, e2e in rows:
        if e2e:
            lines.append(f"#define {db_name.upper()}_{name}_E2E_DATA_ID (0x{did:04X}u)")
    lines += [
        "",
        "/** X(NAME, frame_id, dlc, e2e, data_id) for every message, by frame ID",
        " *  (e2e is 1 for E2E-protected messages, data_id 0 for the others). */",
        "#define ROV_CAN_MESSAGES(X) \\",
    ]
    for name, fid, did, dlc, e2e in rows:
        lines.append(f"    X({name}, 0x{fid:03X}u, {dlc}u, {int(e2e)}, 0x{did:04X}u) \\")
    lines += ["", "#endif /* ROV_CAN_META_H */", ""]
    Path(argv[2]).write_text("\n".join(lines), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
