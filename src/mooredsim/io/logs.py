"""Logging for rules and commands: one log file per rule, progress for long loops."""

from __future__ import annotations

import logging
import os
import sys
import time
from pathlib import Path


_RULE_LOG: str | None = None  # the log file of the running rule (set by rule_logging)


def setup_logging(log_path: str | None = None, level: int = logging.INFO) -> logging.Logger:
    """Send the ``mooredsim`` logger to ``log_path`` (and stderr). Returns the logger.

    Inside a rule (after :func:`rule_logging`) the rule's log stays in place: a library
    function called with ``log_path=None`` or with the rule's own log path keeps it
    rather than starting a new file.
    """
    logger = logging.getLogger("mooredsim")
    if _RULE_LOG is not None and (log_path is None or os.path.abspath(log_path) == _RULE_LOG):
        return logger
    logger.setLevel(level)
    for h in list(logger.handlers):
        logger.removeHandler(h)
        h.close()
    fmt = logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s")
    if log_path:
        Path(log_path).parent.mkdir(parents=True, exist_ok=True)
        fh = logging.FileHandler(log_path, mode="w")
        fh.setFormatter(fmt)
        logger.addHandler(fh)
    sh = logging.StreamHandler(sys.stderr)
    sh.setFormatter(fmt)
    logger.addHandler(sh)
    logger.propagate = False
    return logger


def rule_logging(smk) -> logging.Logger:
    """The one logging set-up of a workflow script (``scripts/*.py``): call it first with
    the ``snakemake`` object.

    - the ``mooredsim`` logger (and Python warnings) go to the rule's log file
      ``smk.log[0]`` and to stderr;
    - an uncaught exception is written to that log with its full traceback (a full disk
      as a :class:`mooredsim.io.atomic.DiskFullError` naming the path), so that the
      rule's log tells why the job failed, not only Snakemake's output;
    - the temporaries an interrupted earlier run of this job left beside its outputs are
      removed (:func:`mooredsim.io.atomic.remove_orphaned_temporaries`).

    Library functions called afterwards with ``log_path=None`` log into the same file.
    """
    global _RULE_LOG
    from mooredsim.io.atomic import remove_orphaned_temporaries

    logs = list(getattr(smk, "log", []) or [])
    if not logs:
        raise ValueError(f"rule {getattr(smk, 'rule', '?')}: a workflow rule needs a log: file (rule_logging)")
    _RULE_LOG = None
    logger = setup_logging(str(logs[0]))
    _RULE_LOG = os.path.abspath(str(logs[0]))
    warn = logging.getLogger("py.warnings")
    for h in list(warn.handlers):
        warn.removeHandler(h)
    for h in logger.handlers:
        warn.addHandler(h)
    warn.propagate = False
    logging.captureWarnings(True)
    rule = getattr(smk, "rule", "?")

    def _log_uncaught(exc_type, exc, tb):
        if issubclass(exc_type, KeyboardInterrupt):
            logger.error("rule %s: interrupted", rule)
        else:
            logger.critical("rule %s failed: %s: %s", rule, exc_type.__name__, exc, exc_info=(exc_type, exc, tb))
        for h in logger.handlers:
            h.flush()

    sys.excepthook = _log_uncaught
    removed = [p for out in getattr(smk, "output", []) for p in remove_orphaned_temporaries(out)]
    wc = getattr(smk, "wildcards", None)
    wildcards = dict(wc.items()) if hasattr(wc, "items") else {}
    logger.info("rule %s%s: started (pid %d)", rule, f" {wildcards}" if wildcards else "", os.getpid())
    for p in removed:
        logger.info("removed %s, left by an interrupted earlier run of this job", p)
    return logger


class Progress:
    """Log ``i/n`` with rate and ETA at most every ``every_s`` seconds."""

    def __init__(self, total: int, label: str, logger: logging.Logger | None = None, every_s: float = 10.0):
        self.total = max(int(total), 1)
        self.label = label
        self.logger = logger or logging.getLogger("mooredsim")
        self.every_s = every_s
        self.t0 = time.perf_counter()
        self.last = -1e9
        self.done = 0

    def step(self, n: int = 1) -> None:
        self.done += n
        now = time.perf_counter()
        if now - self.last >= self.every_s or self.done >= self.total:
            self.last = now
            el = now - self.t0
            rate = self.done / el if el > 0 else float("nan")
            eta = (self.total - self.done) / rate if rate > 0 else float("nan")
            self.logger.info("%s: %d/%d (%.1f/s, ETA %.0f s)", self.label, self.done, self.total, rate, eta)
