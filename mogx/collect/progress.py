"""Progress of a long run: per kind and size, attempts, successes and the rate so far; for the whole run,
successes/s and the time to the goal. A bar a stream on a terminal, a log block every LOG_EVERY_S otherwise."""

import sys
import time

LOG_EVERY_S = 60.0


class Progress:
    def __init__(self, run, store, quiet: bool, out=sys.stderr):
        self.run, self.store, self.quiet, self.out = run, store, quiet, out
        self.start = self.last_log = time.monotonic()
        # what an earlier run of this DIR made: not in this run's rates
        self.attempts_before, self.successes_before = self._totals()
        self.bars = None
        if not quiet and out.isatty():
            from tqdm import tqdm

            total = run.attempts * len(run.streams) if run.attempts is not None else None
            self.bars = [tqdm(total=total, initial=self.attempts_before, desc="all", unit="grasp", file=out,
                              position=0)]
            for i, stream in enumerate(run.resolved):
                self.bars.append(tqdm(total=run.attempts or run.max_attempts, initial=store.attempts(i),
                                      desc=stream.name, unit="grasp", file=out, position=i + 1, leave=False))

    def _totals(self) -> tuple[int, int]:
        n = range(len(self.run.streams))
        return sum(self.store.attempts(i) for i in n), sum(self.store.successes(i) for i in n)

    def remaining_attempts(self, i: int) -> float:
        """Attempts stream i still needs: exact for --attempts; for --successes from its success rate so far,
        at most its --max-attempts (all of them before its first success: a kind may never succeed)."""
        store, run = self.store, self.run
        if store.finished(i):
            return 0
        attempts, successes = store.attempts(i), store.successes(i)
        if run.attempts is not None:
            return run.attempts - attempts
        cap = run.max_attempts - attempts
        return min(cap, (run.successes - successes) * attempts / successes) if successes else cap

    def expected_attempts(self, i: int) -> float:
        """Attempts stream i is likely to need: as remaining_attempts where it has a success; before its
        first, at the rate of the run's streams that have one (still at most its --max-attempts)."""
        store, run = self.store, self.run
        if store.finished(i) or run.attempts is not None or store.successes(i):
            return self.remaining_attempts(i)
        n = range(len(run.streams))
        attempts = sum(store.attempts(j) for j in n if store.successes(j))
        successes = sum(store.successes(j) for j in n)
        cap = self.remaining_attempts(i)
        return min(cap, run.successes * attempts / successes) if successes else cap

    def stream_line(self, i: int) -> str:
        a, s = self.store.attempts(i), self.store.successes(i)
        return f"attempts {a} successes {s} ({s / max(a, 1):.1%})" + ("  done" if self.store.finished(i) else "")

    def run_line(self) -> str:
        attempts, successes = self._totals()
        elapsed = max(time.monotonic() - self.start, 1e-9)
        grasp_rate = (attempts - self.attempts_before) / elapsed
        line = (f"attempts {attempts} successes {successes} "
                f"{(successes - self.successes_before) / elapsed:.3f} successes/s {grasp_rate:.2f} grasps/s")
        if grasp_rate > 0:
            streams = range(len(self.run.streams))
            expected = sum(self.expected_attempts(i) for i in streams)
            most = sum(self.remaining_attempts(i) for i in streams)
            line += f" ETA {_duration(expected / grasp_rate)}"
            if most > expected:  # a kind without a success yet may take up to its --max-attempts
                line += f" (at most {_duration(most / grasp_rate)})"
        return line

    def update(self) -> None:
        if self.quiet:
            return
        if self.bars is not None:
            self.bars[0].n = self._totals()[0]
            self.bars[0].set_postfix_str(self.run_line(), refresh=False)
            for i, bar in enumerate(self.bars[1:]):
                bar.n = self.store.attempts(i)
                bar.set_postfix_str(self.stream_line(i), refresh=False)
            for bar in self.bars:
                bar.refresh()
        elif time.monotonic() - self.last_log >= LOG_EVERY_S:
            self.log()

    def log(self) -> None:
        lines = [f"mogx.collect {time.strftime('%H:%M:%S')}: {self.run_line()}"]
        lines += [f"  {stream.name}: {self.stream_line(i)}" for i, stream in enumerate(self.run.resolved)]
        print("\n".join(lines), file=self.out, flush=True)
        self.last_log = time.monotonic()

    def close(self) -> None:
        for bar in self.bars or []:
            bar.close()


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f}s"
    if seconds < 7200:
        return f"{seconds / 60:.0f}min"
    return f"{seconds / 3600:.1f}h"
