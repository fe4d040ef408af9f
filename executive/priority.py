"""The control loop's scheduling in wall-clock runs (a robot, `sim --realtime`): real-time
(SCHED_FIFO) where the OS allows it, so a browser watching the run or any other busy
process on the machine never delays a cycle; normal scheduling where it does not.

Only the calling thread is changed, and with SCHED_RESET_ON_FORK: processes it starts
(the monitor, a browser) keep normal scheduling."""
from __future__ import annotations

import os


def raise_priority(level: int) -> tuple[str, object]:
    """(what the loop runs at, to say in the summary; what `restore` puts back)."""
    if level <= 0:
        return "normal (control.realtime_priority is 0)", None
    try:
        old = (os.sched_getscheduler(0), os.sched_getparam(0))
        os.sched_setscheduler(0, os.SCHED_FIFO | os.SCHED_RESET_ON_FORK, os.sched_param(level))
    except AttributeError:  # no POSIX real-time scheduling on this OS
        return "normal (this OS has no SCHED_FIFO)", None
    except OSError as exc:
        return (f"normal (SCHED_FIFO {level} not permitted: {exc.strerror}; run as root or give the "
                "interpreter CAP_SYS_NICE)"), None
    return f"SCHED_FIFO {level}", old


def restore(old) -> None:
    """Put back the scheduling `raise_priority` changed."""
    if old is None:
        return
    policy, param = old
    try:
        os.sched_setscheduler(0, policy, param)
    except OSError:
        pass
