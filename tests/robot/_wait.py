"""Waiting in tests for something another thread or process does: poll for the condition."""

import time


def wait_until(condition, what: str, timeout: float = 30.0, every: float = 0.02):
    """``condition()``'s first true value, polled every ``every`` s. Fails naming ``what`` after
    ``timeout`` s: that limit only keeps a broken peer from hanging the test; it is no speed bound."""
    end = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > end:
            raise AssertionError(f"still not {what} after {timeout:g} s")
        time.sleep(every)
