"""The bag being recorded and what the recorder says of it (no rclpy).

Each batch of messages the recorder takes from a subscription is counted first (ticks
missing, messages lost: :mod:`wheelleg_bag.gaps`), then written; its topic is added to
the bag with its first batch. A batch that cannot be written is counted as failed and
named once; only a failing file (OSError) is raised: nothing more can be recorded. What
was missed since the last report makes one warning line (:meth:`RecordingSession.news`),
and the closing line sums up the recording (:func:`closing_report`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

from wheelleg_bag import msgdefs
from wheelleg_bag.gaps import GapReport, RecordingCounter, TopicCounter
from wheelleg_bag.metadata import BagSummary
from wheelleg_bag.notices import Notice
from wheelleg_bag.qos import QosProfile
from wheelleg_bag.recording import RecorderConfig
from wheelleg_bag.writer import BagWriter

#: One message taken: (log time = received [ns since the Unix epoch], publish time = the
#: publisher's source timestamp [ns], serialized CDR bytes, the publisher's DDS sequence
#: number or None).
Entry = tuple[int, int, bytes, int | None]


def _s(n: int) -> str:
    return "" if n == 1 else "s"


class GapNews:
    """Ticks missing and messages lost since the last report, per topic."""

    def __init__(self) -> None:
        self._news: dict[str, list[int]] = {}  # topic -> [ticks missing, lost, stamp [ns]]

    def count(self, name: str, counter: TopicCounter, entries: Sequence[Entry]) -> None:
        """Count ``entries`` of topic ``name`` on its ``counter`` and keep what they miss.

        Losses of a topic that is not per-tick are not news once it has had several
        publishers (joined late, they are not told apart: see :mod:`wheelleg_bag.gaps`);
        what publishers sent before the recorder matched them is only in the closing
        line (a lockstep simulator's first start state is sent again, not missing)."""
        missing = lost = 0
        stamp = None
        for _, _, data, sequence in entries:
            m, n = counter.add(data, sequence)
            if m or n:
                missing += m
                lost += n
                stamp = counter.stamps.last_ns
        if not counter.tick and max(counter.publishers, counter.sequences.publishers) > 1:
            lost = 0
        if missing or lost:
            news = self._news.setdefault(name, [0, 0, 0])
            news[0] += missing
            news[1] += lost
            news[2] = stamp if stamp is not None else (counter.stamps.last_ns or 0)

    def line(self) -> str | None:
        """The warning line of what was missed since the last call (None: nothing)."""
        if not self._news:
            return None
        parts = []
        for name, (missing, lost, stamp) in sorted(self._news.items()):
            what = []
            if missing:
                what.append(f"{missing} tick{_s(missing)} missing before "
                            f"t = {stamp * 1e-9:.3f} s")
            if lost:
                what.append(f"{lost} message{_s(lost)} lost")
            parts.append(f"{name} {', '.join(what)}")
        self._news.clear()
        return "recording gap: " + "; ".join(parts)


@dataclass(frozen=True)
class ClosingReport:
    """The recorder's closing line, and whether nothing was missed (info, else warning)."""

    line: str
    clean: bool


def closing_report(folder: Path, summary: BagSummary, gaps: GapReport,
                   failed: int) -> ClosingReport:
    """The closing line of a bag in ``folder``: messages, topics, duration, gaps and the
    messages that failed to be written."""
    failed_text = f"; {failed} messages failed to be written" if failed else ""
    return ClosingReport(
        f"closed {folder}: {summary.message_count} messages on "
        f"{len(summary.topics)} topics over {summary.duration_ns * 1e-9:.2f} s; "
        f"metadata.yaml written; recording gaps: {gaps.summary()}{failed_text}",
        gaps.clean and not failed,
    )


def ready_line(folder: Path, declared: int, config: RecorderConfig) -> str:
    """The line that says the recorder records to ``folder`` with ``declared`` topics
    subscribed at start (scripts/start.sh waits for it)."""
    return (f"ready: recording to {folder} ({declared} declared topics subscribed; "
            f"compression {config.compression}, flush every {config.flush_period:g} s)")


class RecordingSession:
    """One bag being recorded: batches counted and written, news, the closing report."""

    def __init__(self, writer: BagWriter, tick_topics: Iterable[str]) -> None:
        self.writer = writer
        self.counter = RecordingCounter(tick_topics)
        self.news = GapNews()
        self.failed = 0  # messages taken but not written (a notice named them)
        self._types: dict[str, str] = {}  # topics added to the bag -> their type

    @classmethod
    def start(cls, config: RecorderConfig) -> RecordingSession:
        """A new bag as ``config`` says: its ``output`` with the ``time.strftime``
        fields expanded now (FileExistsError if that folder exists)."""
        writer = BagWriter(Path(time.strftime(config.output)), config.compression,
                           config.chunk_size)
        return cls(writer, config.tick_topics)

    @property
    def folder(self) -> Path:
        """The bag folder."""
        return self.writer.folder

    def __contains__(self, name: str) -> bool:
        """True if topic ``name`` is in the bag."""
        return name in self.writer

    def publishers(self, name: str, count: int) -> None:
        """``count`` publishers of ``name`` are matched now (losses: see gaps)."""
        self.counter.publishers(name, count)

    def record_offers(self, name: str, offers: Sequence[QosProfile]) -> None:
        """The offered QoS profiles metadata.yaml lists for ``name`` are ``offers``."""
        self.writer.set_offered_qos(name, list(offers))

    def write(self, name: str, type_name: str, entries: Sequence[Entry],
              offers: Callable[[], list[QosProfile]]) -> Notice | None:
        """Count and write ``entries`` of topic ``name`` (``type_name``; ``offers()``:
        its offered profiles, asked for when the topic is added). A notice if they
        could not be written (counted in :attr:`failed`); OSError (the bag's file)
        is raised."""
        self.news.count(name, self.counter.topic(name), entries)
        try:
            if self._types.get(name) != type_name:
                self.writer.add_topic(  # a topic in the bag as another type: ValueError
                    name, type_name, offers(), msgdefs.type_hash(type_name),
                    msgdefs.full_definition(type_name), publisher_sequence=True)
                self._types[name] = type_name
            self.writer.write_many(name, entries)
        except OSError:
            raise  # the bag's file: nothing more can be recorded
        except Exception as exc:  # noqa: BLE001 - the recording goes on; counted, said
            self.failed += len(entries)
            return Notice(f"failed {name}", f"{name}: {len(entries)} messages not written "
                          f"({type(exc).__name__}: {exc}); counted as failed")
        return None

    def flush(self) -> None:
        """Close the current chunk and flush the file."""
        self.writer.flush()

    def close(self) -> ClosingReport:
        """Close the bag (MCAP summary, metadata.yaml); the closing report."""
        summary = self.writer.close()
        return closing_report(self.writer.folder, summary, self.counter.report(), self.failed)
