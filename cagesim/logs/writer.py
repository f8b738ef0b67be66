"""Write one run to an MCAP file (:class:`LogWriter`); see :mod:`cagesim.logs` for the layout."""

from __future__ import annotations

import json
import math
import weakref
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from mcap.writer import CompressionType, Writer
from mcap_protobuf.schema import build_file_descriptor_set

from cagesim.jsonable import to_jsonable
from cagesim.logs._mcap_fast import _MessageAppender
from cagesim.logs.format import _SCHEMAS, FORMAT_VERSION, TOPICS, TRIAL_GAP, LogError, _num, strict_schema_problems
from cagesim.logs.scene import FrameTransformEncoder, region_update, scene_update
from cagesim.physics.trial import TrialResult


class LogWriter:
    """Write one run to an MCAP file.

    Parameters
    ----------
    path : str or Path
        Output file (parent folders are created).
    scenario : cagesim.Scenario, optional
        Its TOML text is attached (``scenario.toml``); name and path go to metadata.
    settings : PhysicsSettings or mapping, optional
        Attached as ``settings.json``.
    prediction : JSON-ready object, optional
        The analytic prediction of the run, attached as ``prediction.json``.
    metadata : mapping of str to str, optional
        Extra key/values in the "cagesim" metadata record.
    chunk_size : int
        Uncompressed bytes per chunk (default 64 KiB; the mcap default of 1 MiB would
        keep up to a megabyte in memory only).
    timing : bool
        Also log each trial's wall time in its end record (makes files non-reproducible).
    log_every : int
        Recorded in the metadata (the decimation the caller uses in :func:`run_trial`).

    Use as a context manager; :meth:`finish` also runs when the block raises or is
    interrupted. Methods :meth:`begin_trial`, :meth:`step`, :meth:`end_trial` are what
    :func:`cagesim.physics.trial.run_trial` calls; :meth:`write_json`, :meth:`add_attachment`
    and :meth:`add_metadata` serve other writers (validation campaigns).
    """

    def __init__(
        self,
        path: str | Path,
        *,
        scenario: Any = None,
        settings: Any = None,
        prediction: Any = None,
        metadata: Mapping[str, str] | None = None,
        chunk_size: int = 64 * 1024,
        timing: bool = False,
        log_every: int | None = None,
    ) -> None:
        from cagesim._version import __version__

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "wb")
        self._finished = False
        self.timing = bool(timing)
        try:
            self._w = Writer(
                self._file, chunk_size=int(chunk_size), compression=CompressionType.ZSTD, enable_data_crcs=True
            )
            self._w.start(profile="", library=f"cagesim {__version__}")
            self._channels: dict[str, int] = {}
            self._json_schema_ids: dict[str, int] = {}
            scene_schema = self._protobuf_schema(SceneUpdate)
            tf_schema = self._protobuf_schema(FrameTransform)
            self._scene = self._w.register_channel(TOPICS["scene"], "protobuf", scene_schema)
            self._tf = self._w.register_channel(TOPICS["tf"], "protobuf", tf_schema)
            self._region_ch: int | None = None
            self._scene_schema = scene_schema
            for key in ("trial", "wrench", "metrics"):
                self._json_channel(TOPICS[key])
            self._trial_ch = self._channels[TOPICS["trial"]]
            self._wrench_ch = self._channels[TOPICS["wrench"]]
            self._metrics_ch = self._channels[TOPICS["metrics"]]
            meta = {"version": str(__version__), "format": FORMAT_VERSION}
            if log_every is not None:
                meta["log_every"] = str(int(log_every))
            if scenario is not None:
                meta["scenario"] = str(getattr(scenario, "name", ""))
                if getattr(scenario, "path", None):
                    # the file name only (the path as given may be absolute: not reproducible);
                    # its content travels as the scenario.toml attachment
                    meta["scenario_file"] = Path(str(scenario.path)).name
                if getattr(scenario, "source", ""):
                    self.add_attachment("scenario.toml", scenario.source, "application/toml")
            meta.update({str(k): str(v) for k, v in (metadata or {}).items()})
            self.add_metadata("cagesim", meta)
            if settings is not None:
                data = settings.to_dict() if hasattr(settings, "to_dict") else dict(settings)
                self.add_attachment("settings.json", json.dumps(to_jsonable(data), indent=1), "application/json")
            if prediction is not None:
                self.add_attachment("prediction.json", json.dumps(to_jsonable(prediction), indent=1), "application/json")
            self._w.flush()  # schemas and channels in the first chunk, on disk now
        except BaseException:
            self._file.close()
            raise
        self._tf_encoder = FrameTransformEncoder()
        self._appender = _MessageAppender.bind(self._w)
        self._mesh: tuple[Any, np.ndarray, list[tuple[int, int, int]]] | None = None
        self._step_formats = ("", "")
        self._next_t0_ns = 0
        self._t0_ns = 0
        self._trial: int | None = None
        self._trial_seq = 0
        # wrench of the previous logged step of the trial: None at trial start, else
        # (fx, fy, torque), its t, its ns, and whether its /cagesim/wrench message was written
        self._wrench_prev: tuple[float, float, float] | None = None
        self._wrench_prev_t = 0.0
        self._wrench_prev_ns = 0
        self._wrench_prev_written = True

    # ------------------------------------------------------------ registration
    def _protobuf_schema(self, cls: Any) -> int:
        fds = build_file_descriptor_set(cls)
        return self._w.register_schema(cls.DESCRIPTOR.full_name, "protobuf", fds.SerializeToString())

    def _json_channel(self, topic: str, schema: Mapping[str, Any] | None = None) -> int:
        if topic not in self._channels:
            spec = dict(schema) if schema is not None else _SCHEMAS.get(topic, {"type": "object"})
            problems = strict_schema_problems(spec)
            if problems:  # strict readers (Ajv strict: true) would refuse every message of the topic
                raise LogError(f"the JSON Schema of {topic} is not strict: " + "; ".join(problems))
            name = str(spec.get("title", topic.strip("/").replace("/", ".")))
            sid = self._w.register_schema(name, "jsonschema", json.dumps(spec, sort_keys=True).encode())
            self._channels[topic] = self._w.register_channel(topic, "json", sid)
        return self._channels[topic]

    # --------------------------------------------------------------- generic
    def write_json(self, topic: str, obj: Any, log_time_ns: int, *, schema: Mapping[str, Any] | None = None) -> None:
        """Write one JSON message on ``topic`` at ``log_time_ns`` (registered on first use).

        ``obj`` goes through :func:`cagesim.jsonable.to_jsonable` (numpy, enums, dataclasses,
        NaN → null). ``schema`` (a JSON Schema) is used when the topic is new.
        """
        ch = self._json_channel(topic, schema)
        data = json.dumps(to_jsonable(obj), separators=(",", ":"), allow_nan=False).encode()
        self._w.add_message(ch, int(log_time_ns), data, int(log_time_ns))

    def add_attachment(self, name: str, data: bytes | str, media_type: str = "application/octet-stream") -> None:
        """Attach a file (written immediately, outside chunks)."""
        raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
        self._w.add_attachment(0, 0, name, media_type, raw)

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Add a metadata record (string keys and values)."""
        self._w.add_metadata(name, {str(k): str(v) for k, v in data.items()})

    def add_region(self, rings: Sequence[Any], description: str = "") -> None:
        """Store the analytic capture region: attachment ``capture_region.json`` and an entity
        ``capture_region`` (world frame) on its own topic ``/cagesim/region`` at the next
        trial's start time.

        Its own topic, sent once: Foxglove delivers the last message of every topic before
        the playhead after a seek, so the region stays drawn wherever one seeks (on
        ``/cagesim/scene`` the next trial's scene would replace it). ``rings`` are ``(m, 2)``
        closed outlines (exteriors and holes) in world coordinates.
        """
        rings = [np.asarray(r, dtype=float).reshape(-1, 2) for r in rings]
        doc = {"rings": [r.tolist() for r in rings], "description": description}
        self.add_attachment("capture_region.json", json.dumps(to_jsonable(doc)), "application/json")
        if self._region_ch is None:
            self._region_ch = self._w.register_channel(TOPICS["region"], "protobuf", self._scene_schema)
        ns = self._next_t0_ns
        self._w.add_message(self._region_ch, ns, region_update(rings, ns).SerializeToString(), ns)

    def flush(self) -> None:
        """Close the chunk in progress and flush the file to the OS."""
        self._w.flush()

    @property
    def next_start_ns(self) -> int:
        """Timeline time (ns) at which the next trial will start."""
        return self._next_t0_ns

    # --------------------------------------------------------------- trials
    def _polygon_mesh(self, P: Any) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
        """``V − centroid`` and the triangulation of polygon ``P`` (:func:`_polygon_mesh`)."""
        cached = self._mesh
        if cached is not None and cached[0] is P:
            return cached[1], cached[2]
        local, tris = _polygon_mesh(P)
        self._mesh = (P, local, tris)
        return local, tris

    def begin_trial(
        self, trial_id: int, seed: int, world: Any, shaker: Any = None, info: Mapping[str, Any] | None = None
    ) -> None:
        """Start record and scene (robots, polygon) of a trial at the next free timeline slot."""
        self._t0_ns = self._next_t0_ns
        self._trial = int(trial_id)
        k = self._trial
        self._step_formats = (  # the per-step JSON records, trial id filled in, floats as %r (= repr)
            '{"trial":%d,"t":%%r,"fx":%%r,"fy":%%r,"torque":%%r}' % k,
            '{"trial":%d,"t":%%r,"x":%%r,"y":%%r,"theta":%%r,"penetration":%%r,"kinetic_energy":%%r}' % k,
        )
        self._wrench_prev = None
        self._wrench_prev_written = True
        P = world.polygon
        local, tris = self._polygon_mesh(P)
        labels = _robot_labels(len(world.robots), info)
        update = scene_update(local, tris, world.robots, world.radius, self._t0_ns, labels)
        self._w.add_message(self._scene, self._t0_ns, update.SerializeToString(), self._t0_ns)
        # world → object at the start (and, in end_trial, the end) of every trial, also when
        # no step is logged (--log-every 0, validation trials): the polygon, drawn in frame
        # "object", is then drawable at any playhead
        self._write_transform(self._t0_ns, world.pose())
        record: dict[str, Any] = {
            "event": "start",
            "trial": int(trial_id),
            "seed": int(seed),
            "t0": self._t0_ns / 1e9,
            "polygon": P.vertices.tolist(),
            "robots": np.asarray(world.robots).tolist(),
            "radius": float(world.radius),
            "initial_pose": list(world.pose()),
        }
        field = tuple(getattr(world, "field", (0.0, 0.0)))
        if field != (0.0, 0.0):  # written only when set: logs without a field are as before
            record["field"] = [float(v) for v in field]
        if shaker is not None and hasattr(shaker, "params"):
            record["shaker"] = shaker.params()
        for name, value in (info or {}).items():
            record.setdefault(name, value)
        self.write_json(TOPICS["trial"], record, self._t0_ns)

    def step(
        self,
        t: float,
        pose: tuple[float, float, float],
        wrench: tuple[float, float, float],
        penetration: float,
        kinetic_energy: float,
    ) -> None:
        """Log one step at time ``t``: the transform world → object, the metrics, and the wrench
        when it differs from the previous logged step's (module docstring, "Wrench records")."""
        ns = self._t0_ns + int(round(t * 1e9))
        x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
        t, fx, fy, tq = float(t), float(wrench[0]), float(wrench[1]), float(wrench[2])
        pen, ke = float(penetration), float(kinetic_energy)
        tf = self._tf_encoder.encode(ns, x, y, th)
        wrench_fmt, metrics_fmt = self._step_formats
        w = (fx, fy, tq)
        prev = self._wrench_prev
        changed = prev is None or w != prev or (0.0 in w and _zero_signs(w) != _zero_signs(prev))
        if math.isfinite(t + x + y + th + pen + ke):  # all finite: %r is repr, exact JSON
            me = (metrics_fmt % (t, x, y, th, pen, ke)).encode()
        else:  # NaN/inf as null
            me = (metrics_fmt.replace("%r", "%s") % tuple(map(_num, (t, x, y, th, pen, ke)))).encode()
        if changed:
            if prev is not None and not self._wrench_prev_written:
                self._write_hold()
            items: tuple[tuple[int, bytes], ...] = (
                (self._tf, tf),
                (self._wrench_ch, self._wrench_record(t, w)),
                (self._metrics_ch, me),
            )
        else:
            items = ((self._tf, tf), (self._metrics_ch, me))
        self._wrench_prev, self._wrench_prev_t, self._wrench_prev_ns = w, t, ns
        self._wrench_prev_written = changed
        if self._appender is not None:
            self._appender.add_step(ns, items)
        else:
            for ch, data in items:
                self._w.add_message(ch, ns, data, ns)

    def energy(self, t: float, kinetic: float, potential: float, budget: float | None = None) -> None:
        """Log the mechanical energy per unit mass of the step just logged at ``t`` on
        ``/cagesim/energy`` (:func:`cagesim.physics.trial.run_trial` calls it after :meth:`step`
        for trials under a field or an energy budget; the topic is registered on first use, so
        logs without such trials are as before): ``kinetic``, ``potential`` (``U(c) − U(c₀)``),
        their sum ``total`` and the trial's ``budget`` (left out when None)."""
        ch = self._channels.get(TOPICS["energy"])
        if ch is None:
            ch = self._json_channel(TOPICS["energy"])
        ns = self._t0_ns + int(round(float(t) * 1e9))
        k, u = float(kinetic), float(potential)
        vals = [float(t), k, u, k + u] + ([] if budget is None else [float(budget)])
        fmt = '{"trial":%d,"t":%%s,"kinetic":%%s,"potential":%%s,"total":%%s%s}' % (self._trial or 0, "" if budget is None else ',"budget":%s')
        data = (fmt % tuple(_num(v) for v in vals)).encode()
        if self._appender is not None:
            self._appender.add(ns, ((ch, data),))
        else:
            self._w.add_message(ch, ns, data, ns)

    def _write_transform(self, ns: int, pose: Sequence[float]) -> None:
        x, y, th = (float(v) for v in pose)
        if not math.isfinite(x + y + th):  # a broken trial: keep the last good transform
            return
        self._w.add_message(self._tf, ns, self._tf_encoder.encode(ns, x, y, th), ns)

    def _wrench_record(self, t: float, w: tuple[float, float, float]) -> bytes:
        fmt = self._step_formats[0]
        fx, fy, tq = w
        if math.isfinite(t + fx + fy + tq):
            return (fmt % (t, fx, fy, tq)).encode()
        return (fmt.replace("%r", "%s") % tuple(map(_num, (t, fx, fy, tq)))).encode()

    def _write_hold(self) -> None:
        """The wrench message of the previous logged step (its value, time and log time), which
        was not written because it repeated the one before: the end of a constant stretch."""
        assert self._wrench_prev is not None
        ns = self._wrench_prev_ns
        data = self._wrench_record(self._wrench_prev_t, self._wrench_prev)
        if self._appender is not None:
            self._appender.add(ns, ((self._wrench_ch, data),))
        else:
            self._w.add_message(self._wrench_ch, ns, data, ns)
        self._wrench_prev_written = True

    def end_trial(self, result: TrialResult) -> None:
        """End record with the result (after the hold record of the last logged step's wrench, if
        it was not written); closes the chunk so the trial is on disk."""
        if self._wrench_prev is not None and not self._wrench_prev_written:
            self._write_hold()
        self._wrench_prev = None
        ns = self._t0_ns + int(round(result.sim_time * 1e9))
        self._write_transform(ns, result.final_pose)
        record = {"event": "end", "trial": int(result.trial_id), "result": result.to_dict(wall_time=self.timing)}
        self.write_json(TOPICS["trial"], record, ns)
        self._next_t0_ns = ns + int(round(TRIAL_GAP * 1e9))
        self._trial = None
        self._w.flush()

    # -------------------------------------------------------------- closing
    def finish(self) -> None:
        """Write the summary and close the file (idempotent)."""
        if self._finished:
            return
        self._finished = True
        try:
            self._w.finish()
        finally:
            self._file.close()

    def __enter__(self) -> "LogWriter":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.finish()


#: Meshes of live polygons, by ``id``: (weak reference to the polygon, V − centroid, triangles).
_MESHES: dict[int, tuple[Any, np.ndarray, list[tuple[int, int, int]]]] = {}


def _polygon_mesh(P: Any) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """``V − centroid`` (read-only) and the triangulation (indices into ``P.vertices``) of polygon
    ``P``, computed once per polygon object for the whole process: polygons are immutable, and
    the writers of one process (a run's trials, a campaign's files) usually share one. The
    entry goes when the polygon is garbage-collected."""
    entry = _MESHES.get(id(P))
    if entry is not None and entry[0]() is P:
        return entry[1], entry[2]
    from analytic.decompose import triangulate

    local = P.vertices - P.centroid
    local.setflags(write=False)
    strict = np.flatnonzero(P.turns != 0)
    tris = [(int(strict[i]), int(strict[j]), int(strict[k])) for i, j, k in triangulate(P)]
    key = id(P)
    try:
        def forget(_ref: Any, key: int = key) -> None:
            _MESHES.pop(key, None)

        ref = weakref.ref(P, forget)
    except TypeError:  # not weakly referenceable: no process-wide cache
        return local, tris
    _MESHES[key] = (ref, local, tris)
    return local, tris


def _zero_signs(w: tuple[float, float, float]) -> tuple[float, float, float]:
    """Signs of the components (``copysign``): tells ``-0.0`` from ``0.0``, which ``==`` does not."""
    return (math.copysign(1.0, w[0]), math.copysign(1.0, w[1]), math.copysign(1.0, w[2]))


def _robot_labels(k: int, info: Mapping[str, Any] | None) -> list[str]:
    if info and isinstance(info.get("labels"), list):
        return [str(s) for s in info["labels"]][:k]
    return [str(i) for i in range(k)]


# ======================================================================= reading
