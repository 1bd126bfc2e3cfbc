"""Helpers shared by the FMU test modules."""
import re
import subprocess

ANSI = re.compile(r"\x1b\[[0-9;]*m")
LOG_LINE = re.compile(r"^(DEBUG|INFO|WARNING|ERROR|CRITICAL)\s*\|\s?(.*)$")


def run_fmutool_check(fmutool_exe, fmu, cwd):
    """Run `fmutool -input <fmu> -check`. Its output is one log record per line,
    `LEVEL    | message` (LEVEL in DEBUG/INFO/WARNING/ERROR/CRITICAL, colours only on a tty); every
    problem is an ERROR (or CRITICAL) line, and the exit status is 7 when -check found errors.
    Returns (exit status, [(level, message)], unparsed lines, the whole text)."""
    proc = subprocess.run([fmutool_exe, "-input", str(fmu), "-check"], cwd=cwd,
                          capture_output=True, text=True, timeout=120)
    text = ANSI.sub("", proc.stdout + proc.stderr)
    records, unparsed = [], []
    for line in text.splitlines():
        if not line.strip():
            continue
        m = LOG_LINE.match(line)
        if m:
            records.append((m.group(1), m.group(2)))
        else:
            unparsed.append(line)
    return proc.returncode, records, unparsed, text
