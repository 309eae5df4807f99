#!/usr/bin/env python3
"""Fails when a ctest run skipped a test for anything but a missing CPU feature.

CI provides every prerequisite a test can ask for (the Debian packages, the VGG16 trunk, the shipped model,
../shared), so a test that skips there is a check that silently did not run. The one honest reason to skip
is a CPU that lacks what the test exercises (AVX2, native bf16, VNNI...); such tests say so with a message
that starts "this CPU" (GTEST_SKIP() << "this CPU has no AVX2 + FMA").

    check_skips.py JUNIT_XML [JUNIT_XML...]      (ctest --output-junit FILE)

Prints every skipped test with its reason; exits 1 if any was skipped for another reason, 2 on a bad file.
"""
import re
import sys
import xml.etree.ElementTree as ET

CPU_REASON = re.compile(r"this CPU\b")
# What GoogleTest prints for a skipped test: "[  SKIPPED ] ..." preceded by the message given to GTEST_SKIP.
SKIP_LINE = re.compile(r"^(.*?)\n?\[  SKIPPED \]", re.M)


def skipped_tests(path):
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        print(f"check_skips: cannot read {path}: {e}", file=sys.stderr)
        sys.exit(2)
    for case in root.iter("testcase"):
        skipped = case.find("skipped")
        if skipped is None and case.get("status") not in ("notrun", "skipped", "disabled"):
            continue
        out = case.findtext("system-out") or ""
        message = (skipped.get("message") if skipped is not None else "") or ""
        yield case.get("name", "?"), message, out


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    bad = 0
    total = 0
    for path in argv[1:]:
        for name, message, out in skipped_tests(path):
            total += 1
            text = message + "\n" + out
            reason = next((line.strip() for line in text.splitlines() if CPU_REASON.search(line)), None)
            if reason:
                print(f"check_skips: skipped (CPU): {name}: {reason}")
                continue
            bad += 1
            tail = " | ".join(line.strip() for line in out.strip().splitlines()[-4:]) or message or "(no output)"
            print(f"check_skips: FAIL: {name} was skipped, not for a CPU feature: {tail}")
    print(f"check_skips: {total} skipped, {bad} for a reason CI should have provided")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
