# The profiles space Snakemake's re-evaluations of its job-rate limit a minute apart
# (`max-jobs-per-timespan: 1000/1m`; profiles/default/config.yaml says why). Each pending one is a
# non-daemon threading.Timer that would keep Snakemake alive for up to that minute after the
# last job; when the workflow ends, these hooks cancel them.
import threading


def cancel_pending_reevaluations():
    for timer in threading.enumerate():
        if isinstance(timer, threading.Timer):
            timer.cancel()


onsuccess:
    cancel_pending_reevaluations()


onerror:
    cancel_pending_reevaluations()
