// Several server processes on one shared store (PostgreSQL): each keeps the sessions it
// serves in memory, loads those another process created, drops those another deleted, and
// brings a session up to date with the events another process appended to it. Appends themselves
// are guarded by the store (an append after an event this process has not seen is refused,
// session_routes.cpp turns that into 409).
#include "service_parts.h"

namespace coactive {

void Service::sync_from_store() {
  if (!store_.shared()) return;
  const std::lock_guard sync(sync_mutex_);
  const std::vector<SessionRecord> stored = store_.sessions();
  std::map<std::string, EventRecord> last;
  for (EventRecord& event : store_.last_events()) last[event.session] = std::move(event);
  // A session another process created is kept dormant (rebuilt here on its first request), and
  // one not rebuilt yet is listed with its newest state; only a session whose last event does
  // not record that state (stored by an older build) is rebuilt now.
  std::vector<const SessionRecord*> to_rebuild;
  {
    std::lock_guard lock(mutex_);
    std::set<std::string> ids;
    for (const SessionRecord& record : stored) {
      ids.insert(record.id);
      if (sessions_.count(record.id) || unavailable_.count(record.id)) continue;
      const auto it = last.find(record.id);
      if (!keep_dormant(record, it == last.end() ? nullptr : &it->second)) {
        dormant_.erase(record.id);
        to_rebuild.push_back(&record);
      }
    }
    for (auto it = sessions_.begin(); it != sessions_.end();)
      it = ids.count(it->first) ? std::next(it) : sessions_.erase(it);
    for (auto it = unavailable_.begin(); it != unavailable_.end();)
      it = ids.count(it->first) ? std::next(it) : unavailable_.erase(it);
    for (auto it = dormant_.begin(); it != dormant_.end();)
      it = ids.count(it->first) ? std::next(it) : dormant_.erase(it);
  }
  // Rebuilt outside the lock: other sessions keep being served meanwhile.
  std::map<std::string, std::shared_ptr<Session>> built;
  std::map<std::string, std::pair<SessionRecord, std::string>> failed;
  for (const SessionRecord* record : to_rebuild) {
    try {
      built[record->id] = rebuild(*record);
    } catch (const std::exception& e) {
      failed[record->id] = {*record, e.what()};
    }
  }
  std::lock_guard lock(mutex_);
  for (auto& [id, session] : built) sessions_.emplace(id, std::move(session));
  for (auto& [id, entry] : failed) unavailable_.emplace(id, std::move(entry));
  evict_idle();
  order_.clear();
  for (const SessionRecord& record : stored)
    if (sessions_.count(record.id) || unavailable_.count(record.id) || dormant_.count(record.id))
      order_.push_back(record.id);
}

bool Service::load_from_store(const std::string& id) {
  if (!store_.shared()) return false;
  const std::optional<SessionRecord> record = store_.session(id);
  if (!record) return false;
  // Listed from now on, served or unavailable; unless another request loaded it meanwhile.
  rebuild_and_serve(*record, [&] {
    if (unavailable_.count(id) || dormant_.count(id)) return false;
    order_.push_back(id);
    return true;
  });
  return true;
}

std::shared_ptr<Service::Session> Service::current(std::shared_ptr<Session> session) {
  if (!store_.shared()) return session;
  const std::string id = session->record.id;
  const std::optional<std::int64_t> last = store_.last_event_seq(id);
  if (!last) {
    std::lock_guard lock(mutex_);
    sessions_.erase(id);
    order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
    throw ApiError(404, "no session '" + id + "' (another server process deleted it)", "session");
  }
  std::int64_t seen = 0;
  {
    std::lock_guard lock(session->mutex);
    seen = session->events.empty() ? 0 : session->events.back().seq;
  }
  if (*last == seen) return session;
  // Another process appended: the log here is a prefix of the store's (an append after an
  // event this process has not seen is refused), so the newer events are read and applied in
  // order to the session as it is, as its own feedback would have been. Only when that fails
  // (a correction's trajectory this build cannot read, say) is the session rebuilt whole.
  const std::vector<EventRecord> newer = store_.events_after(id, seen);
  {
    std::lock_guard lock(session->mutex);
    const std::size_t known = session->events.size();
    if (!session->deleted) {
      try {
        for (const EventRecord& event : newer) {
          // Another request may have brought the session this far already.
          if (!session->events.empty() && event.seq <= session->events.back().seq) continue;
          session->events.push_back(event);
          session->apply_last();
        }
        return session;
      } catch (const std::exception&) {
        // Back to the state it had, for requests that still hold it; then rebuilt below.
        session->events.resize(known);
        std::erase_if(session->corrections, [known](const auto& entry) { return entry.first >= known; });
        session->replay_all();
      }
    }
  }
  const std::optional<SessionRecord> record = store_.session(id);
  if (!record) throw ApiError(404, "no session '" + id + "' (another server process deleted it)", "session");
  std::shared_ptr<Session> fresh;
  try {
    fresh = rebuild(*record);
  } catch (const std::exception& e) {
    throw ApiError(503, "session '" + id + "' cannot be rebuilt from the store now: " + e.what(), "session");
  }
  std::lock_guard lock(mutex_);
  sessions_[id] = fresh;
  return fresh;
}

}  // namespace coactive
