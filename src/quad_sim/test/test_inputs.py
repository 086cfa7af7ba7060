"""SeenSamples: a sample that two subscriptions bring is delivered once (no DDS)."""

from __future__ import annotations

from quad_sim.ros.inputs import SeenSamples


def info(source_ns: int, seq: int) -> dict:
    return {"source_timestamp": source_ns, "received_timestamp": source_ns + 1000,
            "publication_sequence_number": seq, "reception_sequence_number": None}


def test_second_delivery_of_a_sample_is_dropped_and_new_samples_pass():
    seen = SeenSamples()
    assert seen.first_time(info(100, 1))
    assert not seen.first_time(info(100, 1))   # the same sample from the other subscription
    assert seen.first_time(info(100, 2))       # same instant, next sequence number: new
    assert seen.first_time(info(200, 1))       # another publisher's first sample: new
    assert not seen.first_time({**info(200, 1), "received_timestamp": 9})  # arrival time is not identity


def test_memory_is_bounded_to_the_most_recent_samples():
    seen = SeenSamples(size=4)
    for k in range(10):
        assert seen.first_time(info(k, k))
    assert not seen.first_time(info(9, 9))     # recent: still remembered
    assert seen.first_time(info(0, 0))         # long gone: forgotten (a window, not a history)
    assert len(seen) == 4
