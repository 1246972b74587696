"""RunResult -> MCAP file with Foxglove schemas, written atomically (temporary file, rename).

The messages come encoded in bulk from ``afsmc.log.encode``; foxglove-sdk's Rust MCAP writer
takes their bytes (one ``log`` call each) and does the chunking and zstd compression.
``LogFile`` is the open file, for a caller that also sends the messages elsewhere (``--live``).
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Mapping
from contextlib import suppress
from pathlib import Path

import orjson
from foxglove.mcap import MCAPCompression, MCAPWriteOptions

import foxglove
from afsmc.log import contract as S
from afsmc.log.deferred import ctrl_c_deferred
from afsmc.log.encode import ChannelSpec, EncodedRun, LogFn, encode_run
from afsmc.sim.result import RunResult

__all__ = ["LogFile", "Send", "open_channels", "write"]


def open_channels(specs: tuple[ChannelSpec, ...],
                  context: foxglove.Context) -> dict[str, LogFn]:
    """topic -> the raw ``log(bytes, log_time)`` of a channel of ``context`` for each spec."""
    logs: dict[str, LogFn] = {}
    for spec in specs:
        schema = foxglove.Schema(name=spec.schema_name, encoding=spec.schema_encoding,
                                 data=spec.schema)
        channel = foxglove.Channel(spec.topic, schema=schema,
                                   message_encoding=spec.message_encoding, context=context)
        logs[spec.topic] = channel.base.log  # bytes straight to the Rust side
    return logs


class LogFile:
    """An MCAP log being written to a temporary file beside ``path``: ``logs`` (topic -> log
    function) takes the messages, ``finish`` writes the records and renames it into place,
    ``discard`` removes it."""

    def __init__(self, path: Path | str, encoded: EncodedRun) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        with suppress(FileNotFoundError):
            self.tmp.unlink()
        self.context = foxglove.Context()
        # zstd level 1: a fifth less writing time than the default level for 11 % more bytes
        # (measured: 0.099 s against 0.128 s for 101,008 messages, 9.0 MB against 8.1 MB)
        options = MCAPWriteOptions(compression=MCAPCompression.Zstd, compression_level=1,
                                   compression_threads=0)
        self.writer = foxglove.open_mcap(str(self.tmp), context=self.context,
                                         writer_options=options)
        self.logs = open_channels(encoded.channels, self.context)

    def finish(self, result: RunResult, encoded: EncodedRun, *, scenario_yaml: str,
               model_xml: str | None, metrics: Mapping[str, float], every: int,
               versions: Mapping[str, str]) -> Path:
        w = self.writer
        w.write_metadata(S.METADATA_RUN, {
            "scenario": result.name, "controller": result.controller,
            "seed": str(result.info.get("seed", "")), "status": result.status,
            "message": result.message, "afsmc_version": versions.get("afsmc", ""),
            "mujoco_version": versions.get("mujoco", ""), "dt": repr(result.dt),
            "steps": str(encoded.rows), "every": str(every),
            "backend": str(result.info.get("backend", "")),
            "state_labels": orjson.dumps(list(result.state_labels)).decode(),
            "term_names": orjson.dumps(list(result.terms)).decode(),
            "adaptive_parameters": str(result.info.get("adaptive_parameters", "")),
            "fuzzy_rules": str(result.info.get("fuzzy_rules", "")),
            "joints": orjson.dumps(list(result.info.get("joints") or S.JOINT_NAMES)).decode(),  # type: ignore[call-overload]
            **{key: orjson.dumps(result.info[key]).decode() for key in ("task_axes", "grasp_frame")
               if key in result.info},
            **({"task": str(result.info["task"])} if result.info.get("task", "position")
               != "position" else {}),  # a pose or pointing task
            **({} if result.info.get("engine") != "arm" else {  # an arm from an MJCF
                "arm": str(result.info.get("arm_source", "")),
                "arm_engine": str(result.info.get("arm_engine", "readable"))}),
        })
        w.write_metadata(S.METADATA_METRICS, {k: repr(float(v)) for k, v in metrics.items()})
        w.write_metadata(S.METADATA_EVENTS, {"events": orjson.dumps([
            {"t": ev.t, "step": ev.step, "kind": ev.kind, "message": ev.message,
             "level": ev.level, "data": ev.data} for ev in result.events]).decode()})
        w.attach(log_time=0, create_time=0, name=S.ATTACHMENT_SCENARIO,
                 media_type="application/yaml", data=scenario_yaml.encode())
        if model_xml:
            w.attach(log_time=0, create_time=0, name=S.ATTACHMENT_MODEL,
                     media_type="application/xml", data=model_xml.encode())
        w.close()
        os.replace(self.tmp, self.path)
        return self.path

    def discard(self) -> None:
        with suppress(Exception):
            self.writer.close()
        with suppress(FileNotFoundError):
            self.tmp.unlink()


#: ``send(encoded, to_file, pressed)`` puts every message of ``encoded`` into the file through
#: ``to_file`` (topic -> log function); ``pressed`` is set once Ctrl-C has been pressed
Send = Callable[[EncodedRun, dict[str, LogFn], threading.Event], None]


def _all_in_time_order(encoded: EncodedRun, to_file: dict[str, LogFn],
                       pressed: threading.Event) -> None:
    encoded.replay(to_file)


def write(
    path: Path | str,
    result: RunResult,
    *,
    scenario_yaml: str,
    model_xml: str | None,
    metrics: Mapping[str, float],
    every: int = 1,
    viewer_rate: float = 50.0,
    versions: Mapping[str, str] | None = None,
    send: Send = _all_in_time_order,
) -> Path:
    """Write ``result`` to ``path`` (atomically). Returns the path. See ``contract`` for topics.

    The 3D scene is drawn from the arm's model (``model_xml``; ``afsmc.log.scene``).
    ``versions``: {"afsmc": ..., "mujoco": ...}.
    ``send``: what puts the messages into the file (``--live`` also publishes them). A Ctrl-C
    while writing lets the file finish, then raises KeyboardInterrupt; any other error leaves
    no file.
    """
    with ctrl_c_deferred() as pressed:
        encoded = encode_run(result, model_xml=model_xml, every=every, viewer_rate=viewer_rate)
        log_file = LogFile(path, encoded)
        try:
            send(encoded, log_file.logs, pressed)
            written = log_file.finish(result, encoded, scenario_yaml=scenario_yaml,
                                      model_xml=model_xml, metrics=metrics, every=every,
                                      versions=versions or {})
        except BaseException:
            log_file.discard()
            raise
    if pressed.is_set():
        raise KeyboardInterrupt
    return written
