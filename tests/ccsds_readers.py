"""Third-party readers on Boresight's CCSDS files (run by tests/tests/ccsds_cli.rs).

Every OEM goes through the Python OEM parser `oem` (python-oem), which checks each header and
metadata keyword against the version's table, and a version 2 OEM also through the CCSDS NDM
parser `ccsds-ndm`. A version 2 AEM goes through `ccsds-ndm`: its whole read when it can; its
3.x releases fail on every AEM 2.0 with ATTITUDE_TYPE = QUATERNION (their KVN builder looks up
the AEM 1.0 schema's element `quaternion_state` in the 2.0 schema, KeyError), so then its own
tokenizer, document dispatch and header and metadata builders read the file, every keyword
written must land in a field of its AEM 2.0 schema, and every data line must be an epoch and
four numbers. Any warning is an error. Prints "<file> ok (...)" per file read.
"""

import dataclasses
import sys
import warnings

warnings.simplefilter("error")

from ccsds_ndm import kvn_builder, kvn_parser
from ccsds_ndm.kvn_tokenizer import tokenize
from ccsds_ndm.ndm_io import NdmIo
from oem import OrbitEphemerisMessage


def version(path):
    with open(path) as f:
        return f.readline().split("=")[1].strip()


def fields_set(obj):
    return {
        f.metadata.get("name")
        for f in dataclasses.fields(obj)
        if f.metadata.get("name") not in (None, "COMMENT") and getattr(obj, f.name) is not None
    }


def kv_keys(lines):
    return {ln.key for ln in lines if isinstance(ln, kvn_parser.KvLine) and ln.key != "COMMENT"}


def aem_by_parts(path):
    """ccsds-ndm's parser and builders on the header, metadata and data lines of an AEM."""
    with open(path) as f:
        doc = kvn_parser.dispatch_document(tokenize(f.read()))
    assert doc.ndm_type.name == "AEMv2", doc.ndm_type
    hints = kvn_builder._hints(doc.ndm_type.clazz)
    header_clazz = kvn_builder._unwrap(hints["header"])
    body = kvn_builder._unwrap(hints["body"])
    segment = kvn_builder._unwrap(kvn_builder._hints(body)["segment"].__args__[0])
    meta_clazz = kvn_builder._unwrap(kvn_builder._hints(segment)["metadata"])
    header = kvn_builder.build_ndm_object(header_clazz, kvn_builder._kvlines_to_rows(doc.header))
    wrote = kv_keys(doc.header) - {"CCSDS_AEM_VERS"}
    assert fields_set(header) == wrote, (fields_set(header), wrote)
    lines = 0
    for s in doc.segments:
        meta = kvn_builder.build_ndm_object(meta_clazz, kvn_builder._kvlines_to_rows(s.meta))
        assert fields_set(meta) == kv_keys(s.meta), (fields_set(meta), kv_keys(s.meta))
        for ln in s.data:
            if isinstance(ln, kvn_parser.PackedDataLine):
                assert len(ln.tokens) == 5, ln.tokens
                [float(t) for t in ln.tokens[1:]]
                lines += 1
    assert lines > 0
    return lines


for path in sys.argv[1:]:
    v = version(path)
    if path.endswith(".oem"):
        states = sum(1 for _ in OrbitEphemerisMessage.open(path).states)
        said = f"oem {v}: {states} states"
        if v == "2.0":
            NdmIo().from_path(path)
            said += "; ccsds-ndm read it"
        print(f"{path} ok ({said})")
    else:
        assert v == "2.0", f"{path}: no Python reader takes AEM {v}"
        try:
            NdmIo().from_path(path)
            print(f"{path} ok (ccsds-ndm read it)")
        except KeyError as e:
            if e.args != ("quaternion_state",):
                raise
            lines = aem_by_parts(path)
            print(f"{path} ok (ccsds-ndm by parts: header, metadata, {lines} attitudes)")
