"""Writers killed with SIGKILL at random moments of ``Library.add``/``remove`` leave a consistent library.

A fork server (``python -c WRITER``) imports skilltransfer once and forks writer processes on demand, so
a hundred kills take seconds, not the hundred seconds of a hundred interpreter start-ups (that variant
is the ``slow`` test). Each writer opens the library and adds (85 %) or removes (15 %) skills in a loop
until it is killed; two writers run at once, contending for the write lock. After every round every row's
file must exist and match its SHA-256; at the end every stored version must load as the skill its row
describes, and a repair must leave no file that no row names.

The second test aims at the one moment SQLite itself makes delicate: a writer killed inside its COMMIT,
whose transaction a later recovery may replay, and another process sweeping leftovers meanwhile.
"""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from skilltransfer.library import Library
from skilltransfer.library.files import STORED, skill_digest
from skilltransfer.skills import save_skill

pytestmark = pytest.mark.skipif(not hasattr(os, "fork") or not hasattr(signal, "SIGKILL"),
                                reason="needs POSIX fork and SIGKILL")

WRITER = r"""
import json, os, random, signal, sys, traceback
from dataclasses import replace
from datetime import datetime, timezone

from skilltransfer.library import Library, SkillNotFoundError
from skilltransfer.skills import load_skill

root, skill_file, mode = sys.argv[1:4]
base = load_skill(skill_file)


def write(seed):
    rng = random.Random(seed)
    library = Library(root)
    i = 0
    while True:
        name = f"skill-{rng.randrange(6)}"
        if rng.random() < 0.15:
            versions = library.versions(name)
            if versions:
                try:
                    library.remove(name, rng.choice(versions).version)
                except SkillNotFoundError:  # the other writer removed it first
                    pass
        else:
            skill = replace(base, name=name, created_at=datetime.now(timezone.utc).isoformat(),
                            metrics={"fit_rmse": rng.random(), "writer": seed, "i": i})
            library.add(skill, tags=[f"t{i % 3}", "killed-test"])
        i += 1


def sweep(when, ready):
    # Open the library, say so on the pipe ``ready``, wait for SIGUSR1, then run an empty write (what
    # repair() does: sweep, commit, delete the orphans) and die inside it before its commit ("early") or
    # after it ("late").
    signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGUSR1])
    library = Library(root)
    library.list()
    os.write(ready, b"r")
    signal.sigwait([signal.SIGUSR1])
    with library._write() as txn:
        print(json.dumps([p.name for p in txn.candidates]), flush=True)
        if when == "early":
            os.kill(os.getpid(), signal.SIGKILL)
    os.kill(os.getpid(), signal.SIGKILL)


print("ready", flush=True)
if mode == "once":
    write(int(sys.argv[4]))
for line in sys.stdin:
    command, argument = line.split()
    if command in ("fork", "sweeper"):
        ready, told = os.pipe()
        pid = os.fork()
        if pid == 0:
            try:
                if command == "fork":
                    write(int(argument))
                sweep(argument, told)
            except BaseException:
                traceback.print_exc()
                sys.stderr.flush()
            os._exit(1)
        os.close(told)  # so that the read below ends if the sweeper dies first
        if command == "sweeper":
            os.read(ready, 1)  # the pid goes out once the sweeper has the library open
        os.close(ready)
        print(pid, flush=True)
    else:
        print(os.waitpid(int(argument), 0)[1], flush=True)
"""

ENV = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")


def _check_round(root):
    with Library(root) as library:
        report = library.check(load=False)
    assert report.ok, report.problems
    return report


def _final_check(root):
    """Every stored version loads as its row's skill; after a repair no file is left that no row names."""
    with Library(root) as library:
        report = library.check(load=True)
        assert report.ok, report.problems
        records = library.list(all_versions=True)
        for record in records:
            loaded = library.get(record.name, record.version)
            assert loaded.name == record.name and skill_digest(loaded) == record.content_sha256
            assert loaded.metrics == record.metrics
        removed = library.repair()
        after = library.check(load=False)
    stored = sorted(p.name for p in (root / "skills").iterdir() if STORED.match(p.name))
    assert after.ok and after.leftovers == ()
    assert stored == sorted({r.path.name for r in records})
    assert list((root / "skills" / ".staging").iterdir()) == []
    return records, report, removed


def _killed(status):
    return os.WIFSIGNALED(status) and os.WTERMSIG(status) == signal.SIGKILL


class ForkServer:
    """``python -c WRITER ... fork``: forks writers (``fork SEED``) and sweepers, reaps them (``wait PID``)."""

    def __init__(self, root, skill_file, errors):
        self.errors = errors
        self._err = open(errors, "w")  # noqa: SIM115 - closed in close()
        self.process = subprocess.Popen([sys.executable, "-c", WRITER, str(root), str(skill_file), "fork"],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._err, text=True,
                                        env=ENV)
        assert self.readline() == "ready"

    def readline(self):
        return self.process.stdout.readline().strip()

    def ask(self, command):
        self.process.stdin.write(command + "\n")
        self.process.stdin.flush()
        return int(self.readline())

    def reap_killed(self, pid):
        status = self.ask(f"wait {pid}")
        assert _killed(status), f"process {pid} ended on its own (status {status}): {self.errors.read_text()}"

    def close(self):
        self.process.stdin.close()
        self.process.wait(timeout=30)
        self._err.close()


def test_a_hundred_sigkills_of_forked_writers_leave_the_library_consistent(tmp_path, skill):
    root, skill_file = tmp_path / "library", save_skill(skill, tmp_path / "base.npz")
    rng = np.random.default_rng(11)
    rounds, writers, max_delay_s = 50, 2, 0.3
    kills, rounds_with_leftovers, staged, unnamed = 0, 0, 0, 0
    server = ForkServer(root, skill_file, tmp_path / "writers.err")
    try:
        for r in range(rounds):
            pids = [server.ask(f"fork {r * writers + w}") for w in range(writers)]
            start = time.monotonic()
            for pid, delay in zip(pids, np.sort(rng.uniform(0.0, max_delay_s, writers))):
                time.sleep(max(0.0, start + delay - time.monotonic()))
                os.kill(pid, signal.SIGKILL)
            for pid in pids:
                server.reap_killed(pid)
                kills += 1
            leftovers = _check_round(root).leftovers
            rounds_with_leftovers += bool(leftovers)
            staged += sum(p.parent.name == ".staging" for p in leftovers)
            unnamed += sum(p.parent.name == "skills" for p in leftovers)
    finally:
        server.close()
    records, _, removed = _final_check(root)
    print(f"{kills} kills, {len(records)} versions stored, {rounds_with_leftovers}/{rounds} rounds left leftovers "
          f"({staged} staging entries, {unnamed} renamed files without a row), {len(removed)} removed by the final repair")
    assert kills == 100
    assert len(records) >= 20  # the writers made progress between kills
    # Kills did land in the middle of writes: before the rename (a staging file) or between the rename
    # and the commit (a complete file no row names yet), the window a wrong order would expose (typically
    # 15-35 staging entries and 1-16 such files).
    assert rounds_with_leftovers >= 3 and staged + unnamed >= 5


@pytest.mark.parametrize("when", ["early", "late"])
def test_a_writer_killed_inside_its_commit_keeps_its_file_when_sqlite_revives_the_commit(tmp_path, skill, when):
    """A writer killed inside COMMIT may have written the WAL's commit frame unknown to the WAL index: live
    processes see no new row, the next recovery (a process opening the library alone) replays it, unless a
    later commit overwrote those frames. A second process that sweeps in between must not delete that
    file, whether it dies before its own commit ("early": the commit may be revived, the file must stay)
    or after its commit and deletions ("late": its commit must have overwritten the frames first)."""
    root, skill_file = tmp_path / "library", save_skill(skill, tmp_path / "base.npz")
    rng = np.random.default_rng(13)
    trials, revived = 0, 0
    server = ForkServer(root, skill_file, tmp_path / "writers.err")
    try:
        # About one kill in ten lands inside the COMMIT (6-30 % measured); "early" stops after two revivals.
        while trials < (80 if when == "early" else 40) and not (when == "early" and revived >= 2):
            trials += 1
            sweeper = server.ask(f"sweeper {when}")
            writer = server.ask(f"fork {1000 + trials}")
            time.sleep(rng.uniform(0.05, 0.2))
            os.kill(writer, signal.SIGKILL)
            server.reap_killed(writer)
            os.kill(sweeper, signal.SIGUSR1)
            unnamed = set(json.loads(server.readline()))  # what the sweeper saw as files without a row
            server.reap_killed(sweeper)
            with Library(root) as library:  # alone: SQLite recovers the WAL
                report = library.check(load=False)
                named = {r.path.name for r in library.list(all_versions=True)}
            assert report.ok, report.problems
            revived += bool(unnamed & named)
    finally:
        server.close()
    _final_check(root)
    print(f"{when}: {revived}/{trials} trials revived a commit the sweeper had not seen")
    if when == "early":
        assert revived >= 1  # the scenario did happen


@pytest.mark.slow
def test_a_hundred_sigkills_of_fresh_writer_processes(tmp_path, skill):
    root, skill_file = tmp_path / "library", save_skill(skill, tmp_path / "base.npz")
    rng = np.random.default_rng(12)
    kills, rounds_with_leftovers = 0, 0
    for i in range(100):
        writer = subprocess.Popen([sys.executable, "-c", WRITER, str(root), str(skill_file), "once", str(i)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
        assert writer.stdout.readline().strip() == "ready"
        time.sleep(rng.uniform(0.0, 0.4))
        writer.send_signal(signal.SIGKILL)
        _, stderr = writer.communicate(timeout=30)
        assert writer.returncode == -signal.SIGKILL, stderr
        kills += 1
        rounds_with_leftovers += bool(_check_round(root).leftovers)
    records, _, _ = _final_check(root)
    print(f"{kills} kills of fresh processes, {len(records)} versions stored, {rounds_with_leftovers}/100 left leftovers")
    assert kills == 100 and len(records) >= 20 and rounds_with_leftovers >= 3
