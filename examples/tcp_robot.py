"""A user's robot behind a TCP connection, driven by pacexec's executive on the wall clock.

The robot is a server (here in the same process, on 127.0.0.1 and a port the system picks)
that speaks JSON lines; each request carries an ``id`` and its reply comes back with the same
``id``, so slow requests (``arrived``, ``observe``) do not hold up quick ones::

    -> {"id": 1, "op": "move", "target": 0.25, "speed": 2.0}   <- {"id": 1, "eta_in": 0.125}
    -> {"id": 2, "op": "position"}                             <- {"id": 2, "x": 0.1}
    -> {"id": 3, "op": "stop"}                                 <- {"id": 3, "x": 0.1}
    -> {"id": 4, "op": "arrived"}                              <- {"id": 4, "x": 0.25}
    -> {"id": 5, "op": "observe", "duration": 0.05}            <- {"id": 5, "z": 0.93}
    a request that fails                                       <- {"id": 6, "error": "..."}

:class:`TcpRobot` is the user's code that pacexec needs: the five coroutines of
:class:`pacexec.Robot`. pacexec puts a deadline around each call; when the server drops the
connection every call raises :class:`ConnectionResetError`, the mission ends in a fault, and
the server, which stops its robot whenever its client goes away, leaves the robot standing.

Run it::

    python examples/tcp_robot.py                 # a mission over TCP (exit 0)
    python examples/tcp_robot.py --drop-after 9  # the server drops the link (exit 1)
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import itertools
import json
import math
import sys
from types import TracebackType
from typing import Any

import numpy as np

import pacexec

#: A fast world (the default one, twenty times smaller and four times faster): under a second.
#: Like scenarios/default.yaml, the robot starts halfway to x*, where looking pays: from further
#: back it would take the hallway at once, without looking (docs/model.md section 10).
WORLD = pacexec.World(
    x0=0.5,
    x_star=1.0,
    x_gate=1.05,
    l_after=0.5,
    l_detour=3.0,
    v_max=2.0,
    t_obs=0.05,
    vision_a=1.0,
    p_passable=0.4,
)
#: Its planner: a small tau, so that planning stays a share of the mission in this fast world.
PLANNER = pacexec.PlannerSettings(tau=0.0003)


# -- the robot server (the robot's side of the link) ---------------------------------------


class RobotServer:
    """A simulated robot answering JSON lines; it stops the robot when a client goes away.

    ``drop_after``: drop each connection after that many requests (to show a lost link).
    """

    def __init__(
        self, world: pacexec.World, *, true_width: float, seed: int, drop_after: int | None
    ) -> None:
        rng = np.random.default_rng(seed)
        self.robot = pacexec.SimulatedRobot(world, true_width=true_width, rng=rng)
        self.drop_after = drop_after
        self._server: asyncio.Server | None = None
        self._clients: set[asyncio.Task[Any]] = set()

    @property
    def port(self) -> int:
        """The port the server listens on."""
        assert self._server is not None
        return int(self._server.sockets[0].getsockname()[1])

    async def __aenter__(self) -> RobotServer:
        self._server = await asyncio.start_server(self._serve, "127.0.0.1", 0)
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        assert self._server is not None
        self._server.close()
        await self._server.wait_closed()
        # Let each client's handler finish (it stops the robot), but not for ever.
        await asyncio.wait_for(asyncio.gather(*self._clients, return_exceptions=True), 2.0)

    async def _serve(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        me = asyncio.current_task()
        assert me is not None
        self._clients.add(me)
        answering: set[asyncio.Task[None]] = set()
        requests = 0
        try:
            while line := await reader.readline():
                requests += 1
                if self.drop_after is not None and requests > self.drop_after:
                    print(f"server: dropping the connection at request {requests}")
                    break
                request = _json_object(line)
                if isinstance(request, str):  # not a request: said to the client, and logged
                    print(f"server: rejected a request: {request}")
                    _send(writer, {"id": None, "error": request})
                    continue
                task = asyncio.create_task(self._answer(request, writer))
                answering.add(task)
                task.add_done_callback(answering.discard)
        finally:
            for task in answering:
                task.cancel()
            await asyncio.gather(*answering, return_exceptions=True)
            x = await self.robot.stop()  # the dead-man switch: no client, no motion
            print(f"server: client gone, robot stopped at x={x:.3f}")
            writer.close()
            with contextlib.suppress(ConnectionError):
                await writer.wait_closed()
            self._clients.discard(me)

    async def _answer(self, request: dict[str, Any], writer: asyncio.StreamWriter) -> None:
        try:
            reply = {"id": request.get("id"), **await self._do(request)}
        except Exception as exc:  # the client gets the error, the server goes on
            reply = {"id": request.get("id"), "error": f"{type(exc).__name__}: {exc}"}
        _send(writer, reply)
        with contextlib.suppress(ConnectionError):
            await writer.drain()

    async def _do(self, request: dict[str, Any]) -> dict[str, float]:
        robot, op = self.robot, request.get("op")
        if op == "position":
            return {"x": await robot.position()}
        if op == "move":
            target, speed = _number(request, "target"), _number(request, "speed")
            eta = await robot.move_to(target, speed)
            return {"eta_in": eta - asyncio.get_running_loop().time()}
        if op == "stop":
            return {"x": await robot.stop()}
        if op == "arrived":
            return {"x": await robot.arrived()}
        if op == "observe":
            return {"z": await robot.observe(_number(request, "duration"))}
        raise ValueError(f"unknown op {op!r:.40}")


# -- the user's robot class (pacexec's side of the link) -----------------------------------


class TcpRobot:
    """A :class:`pacexec.Robot` whose every call is one JSON request to a robot server.

    A listener task matches replies to requests by ``id``. When the connection is lost,
    pending and later calls raise :class:`ConnectionResetError`. Use ``async with`` (or
    :meth:`aclose`) so that the listener task ends with the robot.
    """

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        self._reader = reader
        self._writer = writer
        self._ids = itertools.count(1)
        self._pending: dict[int, asyncio.Future[dict[str, Any]]] = {}
        self._lost: ConnectionResetError | None = None
        self._listener = asyncio.create_task(self._listen(), name="tcp-robot-listener")

    @classmethod
    async def connect(cls, host: str, port: int) -> TcpRobot:
        """Open a connection to the robot server."""
        reader, writer = await asyncio.open_connection(host, port)
        return cls(reader, writer)

    async def __aenter__(self) -> TcpRobot:
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        await self.aclose()

    async def aclose(self) -> None:
        """Stop listening and close the connection."""
        self._listener.cancel()
        await asyncio.gather(self._listener, return_exceptions=True)
        self._writer.close()
        with contextlib.suppress(ConnectionError):
            await self._writer.wait_closed()

    # -- the Robot protocol ----------------------------------------------------------------

    async def position(self) -> float:
        """Where the robot is."""
        return _number(await self._request("position"), "x")

    async def move_to(self, target: float, speed: float) -> float:
        """Start a move; the server's ETA, as a time on this loop's clock."""
        reply = await self._request("move", target=target, speed=speed)
        return asyncio.get_running_loop().time() + _number(reply, "eta_in")

    async def stop(self) -> float:
        """Stop; where the robot stopped."""
        return _number(await self._request("stop"), "x")

    async def arrived(self) -> float:
        """Wait for the move to end; where it ended."""
        return _number(await self._request("arrived"), "x")

    async def observe(self, duration: float) -> float:
        """Observe the gate; the measured width."""
        return _number(await self._request("observe", duration=duration), "z")

    # -- the link --------------------------------------------------------------------------

    async def _request(self, op: str, **arguments: float) -> dict[str, Any]:
        if self._lost is not None:
            raise self._lost
        ident = next(self._ids)
        reply_future: asyncio.Future[dict[str, Any]] = asyncio.get_running_loop().create_future()
        self._pending[ident] = reply_future
        try:
            self._writer.write((json.dumps({"id": ident, "op": op, **arguments}) + "\n").encode())
            await self._writer.drain()
            reply = await reply_future
        finally:  # also when pacexec's deadline cancels the call: a late reply is dropped
            del self._pending[ident]
        if "error" in reply:
            raise RuntimeError(f"the robot refused {op}: {reply['error']}")
        return reply

    async def _listen(self) -> None:
        """Match replies to requests; a reply that is not a JSON object breaks the link.

        Such a reply cannot be matched to its request, so every pending and later call fails
        at once, saying why, rather than waiting out its deadline. Whatever else ends this
        task (a bug, its cancellation by :meth:`aclose`), the link is marked broken too: no
        call may wait for a reply that nobody is listening for.
        """
        try:
            while line := await self._reader.readline():
                reply = _json_object(line)
                if isinstance(reply, str):
                    raise ValueError(f"the robot server sent {reply}")
                ident = reply.get("id")
                # An id is an int and never a bool: JSON's true is not request 1.
                waiting = self._pending.get(ident) if type(ident) is int else None
                if waiting is not None and not waiting.done():
                    waiting.set_result(reply)
            self._lost = ConnectionResetError("the robot server closed the connection")
        except (ConnectionError, ValueError) as exc:
            self._lost = ConnectionResetError(f"the link to the robot broke: {exc}")
        except BaseException as exc:
            self._lost = ConnectionResetError(
                f"the link to the robot broke: its listener stopped ({type(exc).__name__})"
            )
            raise
        finally:
            if self._lost is None:  # pragma: no cover - every way out above sets it
                self._lost = ConnectionResetError("the link to the robot broke")
            for waiting in self._pending.values():
                if not waiting.done():
                    waiting.set_exception(self._lost)


# -- the wire format: JSON objects, finite numbers ------------------------------------------


def _json_object(line: bytes) -> dict[str, Any] | str:
    """The JSON object on ``line``, or what is wrong with it (a short line to log or send)."""
    try:
        document = json.loads(line)
    except ValueError as exc:
        return f"not JSON ({exc}): {line[:60]!r}"
    except RecursionError:  # json's decoder recurses once per level of [[[...
        return f"not JSON (nested too deeply): {line[:60]!r}"
    if not isinstance(document, dict):
        return f"not a JSON object: {line[:60]!r}"
    return document


def _number(message: dict[str, Any], key: str) -> float:
    """``message[key]`` as a finite float, or ValueError saying what came instead."""
    value = message.get(key)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"expected a finite number as {key!r}, got {value!r:.60}")
    return float(value)


def _send(writer: asyncio.StreamWriter, message: dict[str, Any]) -> None:
    writer.write((json.dumps(message) + "\n").encode())


# -- the mission ---------------------------------------------------------------------------


class PrintedTrace:
    """A :class:`pacexec.TraceSink` that prints each event in one short line."""

    def write_line(self, line: str) -> None:
        """Print the event's time, name and most telling fields."""
        event = json.loads(line)
        keys = ("x", "target", "case", "reason", "classification", "route", "error", "outcome")
        shown = {k: event[k] for k in keys if event.get(k) is not None}
        details = " ".join(
            f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in shown.items()
        )
        print(f"  {event['t']:6.3f} s  {event['event']:<19}{details}")


async def mission(drop_after: int | None) -> int:
    """Serve a robot, drive it over TCP with pacexec, and report; the exit status."""
    server = RobotServer(WORLD, true_width=0.9, seed=0, drop_after=drop_after)
    async with server, await TcpRobot.connect("127.0.0.1", server.port) as robot:
        print(f"client: connected to the robot server on 127.0.0.1:{server.port}")
        planner = pacexec.AnytimePlanner(WORLD, settings=PLANNER)
        trace = pacexec.Trace(PrintedTrace())
        executive = pacexec.Executive(
            WORLD, robot, planner, "parallel", trace=trace, call_timeout=1.0
        )
        result = await executive.run()
    print(f"outcome {result.outcome}" + (f": {result.cause}" if result.cause else ""))
    print(
        f"route {result.route}, {result.mission_time:.2f} s, {result.cycles} planning cycle(s), "
        f"{len(result.observations)} observation(s)"
    )
    return 0 if result.outcome == "normal" else 1


def main(argv: list[str] | None = None) -> int:
    """The command line of the example."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument(
        "--drop-after", type=int, metavar="N", help="the server drops the link after N requests"
    )
    args = parser.parse_args(argv)
    return pacexec.run(mission(args.drop_after), clock="wall")


if __name__ == "__main__":
    sys.exit(main())
