"""MCAP run logs: one file per run, Foxglove topics for viewing, JSON topics for the project.

Layout of a log (``LogWriter`` writes it, :func:`read_log` reads it back)::

    attachments   scenario.toml (the scenario's TOML text), settings.json (PhysicsSettings),
                  prediction.json (the analytic prediction, if any), capture_region.json
                  (outline rings of the analytic capture region, if computed)
    metadata      "cagesim": version, scenario name and path, log_every, format version
                  plus any ``metadata=`` / :meth:`LogWriter.add_metadata` records
    /cagesim/scene    foxglove.SceneUpdate (protobuf) at every trial start: entity "polygon"
                      drawn in frame "object", entity "robots" (discs) in frame "world";
                      entity "capture_region" (outlines, frame "world") once, if computed
    /cagesim/tf       foxglove.FrameTransform (protobuf) world → object, every logged step
    /cagesim/trial    JSON {"event": "start", trial, seed, t0, polygon, robots, radius, shaker, ...info}
                      and {"event": "end", trial, result: TrialResult.to_dict()}; a trial under a
                      constant field adds "field": [fx, fy] (acceleration, length / T²) to its start
                      record, one under an energy budget "energy_budget" (E_inject per unit mass),
                      and their results carry max_energy, max_potential (and energy_budget,
                      budget_clamps) — keys absent otherwise, so older logs read the same
                      (format version unchanged: the additions are optional keys)
    /cagesim/wrench   JSON {trial, t, fx, fy, torque}: the wrench of the logged steps, written only
                      when it changes (see "Wrench records" below)
    /cagesim/metrics  JSON {trial, t, x, y, theta, penetration, kinetic_energy}
    /cagesim/energy   JSON {trial, t, kinetic, potential, total, budget}: per unit mass, at every
                      logged step of a trial under a field or an energy budget (the topic exists
                      only in logs with such trials; "budget" only under a budget; see
                      :func:`cagesim.physics.trial.run_trial`, "Logged energy")
    other topics      JSON written with :meth:`LogWriter.write_json` (validation samples, reports)

Encoding choice: Foxglove's own schemas are protobuf (the official
``foxglove-schemas-protobuf`` classes, schemas registered as FileDescriptorSets the
way ``mcap-protobuf-support`` does), so Foxglove renders the scene with no setup.
The project's topics are JSON with a JSON Schema (``message_encoding="json"``):
self-describing, readable with any MCAP tool, plottable in Foxglove, and they can
evolve without regenerating code. Floats are written with ``repr`` (exact round trip).

Wrench records: the wrench a logged step carries is the one applied during the step's
last substep (what :func:`cagesim.physics.trial.run_trial` hands :meth:`LogWriter.step`; the
trial's initial state carries zero). The shakers' wrenches are piecewise constant
(:class:`~cagesim.physics.shakers.RandomWrenchShaker` holds each pulse for many steps), so a
``/cagesim/wrench`` message is written only at a logged step whose wrench differs from
the previous logged step's (``!=`` on a component, or a zero that changed sign: ``-0.0``
is a change from ``0.0``; NaN always counts as a change) — the first
logged step of a trial always — and means "the logged steps carry this wrench from
``t`` on, until the next message". Just before a change, and at the trial's end, the
last logged step that held the old value is written too (the *hold* record), so the
messages are exactly the corners of the per-step wrench curve and a line plot of the
topic (Foxglove's Plot panel) draws the same curve as when every step was written.
:func:`read_log` rebuilds the per-step ``TrialLog.wrenches`` by zero-order hold onto the
logged step times (the ``/cagesim/metrics`` times): the same array as when every step
was written. It is a record of the sampled series, not of every change between logged
steps (with ``--log-every K`` a pulse shorter than K steps may fall between samples,
as before). A shaker whose wrench changes every substep (the adversarial one) gets a
message at every logged step. Format 1 files (a message at every logged step) read the
same way.

Timeline: message times (``log_time`` and the Foxglove timestamps) are the trial's
simulation time plus the trial's start offset ``t0``; trials follow one another,
each starting ``TRIAL_GAP`` time units after the previous one ended. One time unit
is one second on the Foxglove timeline.

Durability: chunks are small (``chunk_size``, 64 KiB by default) and zstd-compressed;
the chunk in progress is closed at the end of every trial, and :meth:`LogWriter.finish`
runs on every exit path of the ``with`` block (exceptions and Ctrl-C too). A process
killed mid-run loses only the chunk in progress; :func:`read_log` reads such a file
up to its last complete record and reports what was lost. A file whose bytes were altered
(a chunk or attachment failing its CRC, the data-section or summary CRC of a file that ends
with its footer, an undecodable record) is not "cut short": :func:`read_log` raises
:class:`CorruptLogError` naming the first byte of the altered part.

Determinism: nothing depends on the wall clock — wall time is not logged unless
``timing=True`` — so the same run gives a byte-identical file.
"""

from cagesim.logs.format import (
    FORMAT_VERSION,
    TOPICS,
    TRIAL_GAP,
    CorruptLogError,
    EmptyLogError,
    LogError,
    NotMcapError,
)
from cagesim.logs.reader import JsonMessage, LogData, RunInfo, TrialLog, read_log
from cagesim.logs.writer import LogWriter

__all__ = [
    "LogWriter",
    "read_log",
    "LogData",
    "RunInfo",
    "TrialLog",
    "JsonMessage",
    "LogError",
    "NotMcapError",
    "CorruptLogError",
    "EmptyLogError",
    "TOPICS",
    "TRIAL_GAP",
    "FORMAT_VERSION",
]
