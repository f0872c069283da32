#include "pingpose/gs/replay_source.hpp"

#include <algorithm>
#include <cmath>

#include "pingpose/gs/command_tracker.hpp"

namespace pingpose::gs {

ReplaySource::ReplaySource(std::shared_ptr<const session::SessionReader> reader)
    : reader_(std::move(reader)) {
  start_us_ = reader_->startUs();
  end_us_ = reader_->endUs();
  time_us_ = start_us_;
  for (std::size_t i : reader_->itemsOf(session::ItemKind::kCommand)) {
    if (auto item = reader_->item(i)) {
      const auto& c = std::get<protocol::Command>(item->value);
      command_kinds_[c.id] = c.kind();
    }
  }
}

void ReplaySource::drain(std::vector<TelemetryItem>& out) {
  const session::SessionReader& r = *reader_;
  const std::size_t end = r.seekItem(time_us_ + 1);  // items at or before time_us_
  if (next_item_ >= end) return;
  // Only the newest thumbnail of a batch is shown: decoding the others (a refill after a
  // seek may span an hour of them) would be wasted.
  const auto last_thumbnail = r.latestOf(session::ItemKind::kThumbnail, time_us_);
  for (std::size_t i = next_item_; i < end; ++i) {
    const session::ItemKind kind = r.itemKind(i);
    using K = session::ItemKind;
    if (kind == K::kThumbnail && (!last_thumbnail || *last_thumbnail != i)) continue;
    if (kind == K::kHeartbeat || kind == K::kGainChange || kind == K::kNote || kind == K::kMetadata)
      continue;
    auto item = r.item(i);
    if (!item) continue;
    switch (kind) {
      case K::kState:
        out.emplace_back(std::get<protocol::StateMessage>(item->value));
        break;
      case K::kEvent:
        out.emplace_back(std::get<protocol::Event>(item->value));
        break;
      case K::kAutopilot:
        out.emplace_back(std::get<protocol::AutopilotStatus>(std::move(item->value)));
        break;
      case K::kThumbnail:
        out.emplace_back(std::get<protocol::Thumbnail>(std::move(item->value)));
        break;
      case K::kConfig:
        out.emplace_back(std::get<protocol::ConfigText>(std::move(item->value)));
        break;
      case K::kCommand: {
        // The recorder's command id serves as the ticket: unique within one session.
        const auto& c = std::get<protocol::Command>(item->value);
        CommandUpdate u;
        u.ticket = c.id;
        u.command_id = c.id;
        u.kind = c.kind();
        u.phase = CommandUpdate::Phase::kSent;
        u.description = describe(c.body);
        out.emplace_back(std::move(u));
        break;
      }
      case K::kAck: {
        const auto& a = std::get<protocol::Ack>(item->value);
        CommandUpdate u;
        u.ticket = a.command_id;
        u.command_id = a.command_id;
        u.kind = a.kind;
        u.phase = CommandUpdate::Phase::kAck;
        u.ack = a;
        out.emplace_back(std::move(u));
        break;
      }
      case K::kCommandTimeout: {
        const auto& t = std::get<session::CommandTimeout>(item->value);
        CommandUpdate u;
        u.ticket = t.command_id;
        u.command_id = t.command_id;
        u.phase = CommandUpdate::Phase::kTimedOut;
        if (const auto it = command_kinds_.find(t.command_id); it != command_kinds_.end())
          u.kind = it->second;
        out.emplace_back(std::move(u));
        break;
      }
      default:
        break;
    }
  }
  next_item_ = end;
}

void ReplaySource::play() {
  if (time_us_ >= end_us_) seek(start_us_);  // play at the end starts over
  playing_ = true;
}

void ReplaySource::pause() {
  playing_ = false;
}

void ReplaySource::setSpeed(double speed) {
  speed_ = std::clamp(speed, kMinReplaySpeed, kMaxReplaySpeed);
}

void ReplaySource::advance(double wall_s) {
  if (!playing_ || !(wall_s > 0)) return;
  const double step_us = wall_s * speed_ * 1e6 + fraction_us_;
  const double whole = std::floor(step_us);
  fraction_us_ = step_us - whole;
  const double target = static_cast<double>(time_us_) + whole;
  if (target >= static_cast<double>(end_us_)) {
    time_us_ = end_us_;
    fraction_us_ = 0;
    playing_ = false;
  } else {
    time_us_ = static_cast<std::uint64_t>(target);
  }
}

void ReplaySource::seek(std::uint64_t time_us) {
  time_us = std::clamp(time_us, start_us_, end_us_);
  fraction_us_ = 0;
  // Going back, or to a time before items already handed out: start over.
  if (time_us < time_us_) {
    reset_ = true;
    next_item_ = 0;
  }
  time_us_ = time_us;
}

bool ReplaySource::nextEvent() {
  const auto e = reader_->nextEvent(time_us_);
  if (!e) return false;
  seek(reader_->itemTimeUs(*e));
  return true;
}

bool ReplaySource::previousEvent() {
  const auto e = reader_->previousEvent(time_us_);
  if (!e) return false;
  seek(reader_->itemTimeUs(*e));
  return true;
}

bool ReplaySource::takeReset() {
  const bool r = reset_;
  reset_ = false;
  return r;
}

}  // namespace pingpose::gs
