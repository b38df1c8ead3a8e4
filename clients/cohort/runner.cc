#include "clients/cohort/runner.h"

#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "balance/v1/balance.grpc.pb.h"
#include "clients/cli/output.h"
#include "clients/io/atomic_file.h"
#include "clients/io/input_error.h"
#include "clients/transport/grpc_channel.h"
#include "clients/transport/rest_cohort.h"

namespace balance::clients {
namespace {

using Stream = grpc::ClientReaderWriter<v1::CohortRequest, v1::CohortResult>;

bool Retryable(int code) { return code == grpc::UNAVAILABLE || code == grpc::RESOURCE_EXHAUSTED; }

// Work shared by the streams: subject indices still to score.
class WorkQueue {
 public:
  explicit WorkQueue(std::deque<size_t> items) : items_(std::move(items)) {}
  bool Take(size_t* index) {
    std::lock_guard<std::mutex> lock(mu_);
    if (items_.empty()) return false;
    *index = items_.front();
    items_.pop_front();
    return true;
  }
  void Return(const std::vector<size_t>& indices) {
    std::lock_guard<std::mutex> lock(mu_);
    items_.insert(items_.begin(), indices.begin(), indices.end());
  }
  size_t Size() {
    std::lock_guard<std::mutex> lock(mu_);
    return items_.size();
  }

 private:
  std::mutex mu_;
  std::deque<size_t> items_;
};

class CohortRun {
 public:
  CohortRun(const std::vector<CohortSubject>& subjects, const CohortSettings& settings, Journal& journal,
            Progress& progress, std::deque<size_t> pending)
      : subjects_(subjects), settings_(settings), journal_(journal), progress_(progress),
        queue_(std::move(pending)),
        stub_(settings.connection.rest_url.empty()
                  ? v1::BalanceService::NewStub(MakeGrpcChannel(settings.connection))
                  : nullptr) {}

  void Run(CohortOutcome* outcome) {
    std::vector<std::thread> workers;
    const int streams = std::max(1, settings_.streams);
    for (int s = 0; s < streams; ++s) workers.emplace_back([this] { Worker(); });
    for (auto& w : workers) w.join();
    std::lock_guard<std::mutex> lock(mu_);
    outcome->ok = ok_;
    outcome->input_errors = input_errors_;
    outcome->server_errors = server_errors_;
    outcome->cache_hits = cache_hits_;
    outcome->unfinished = queue_.Size();
    outcome->last_stream_error = last_error_;
  }

 private:
  // Runs calls (gRPC streams or REST batches) until the queue is empty or
  // the retries are spent.
  void Worker() {
    int failures = 0;
    double backoff_s = settings_.connection.retry_backoff_s;
    std::unique_ptr<RestCohortClient> rest;
    if (!settings_.connection.rest_url.empty()) {
      rest = std::make_unique<RestCohortClient>(settings_.connection);
    }
    while (queue_.Size() > 0) {
      std::string error;
      const size_t answered = CallOnce(rest.get(), &error);
      if (error.empty() && queue_.Size() == 0) return;
      if (answered > 0) {
        failures = 0;
        backoff_s = settings_.connection.retry_backoff_s;
      }
      if (!error.empty() || answered == 0) {
        if (++failures > settings_.connection.retries) return;
        std::this_thread::sleep_for(std::chrono::duration<double>(backoff_s));
        backoff_s = std::min(backoff_s * 2.0, 8.0);
      }
    }
  }

  void WriteResult(size_t index, const std::string& body_key, const std::string& body_json,
                   const JournalEntry& entry, const std::string& cache) {
    const CohortSubject& s = subjects_[index];
    nlohmann::ordered_json head = {{"pseudonym", s.pseudonym},
                                   {"condition", s.condition},
                                   {"trials", s.files.size()},
                                   {"status", entry.ok ? "ok" : "error"}};
    std::string json = head.dump();
    json.pop_back();  // '}'
    json += ",\"" + body_key + "\":" + body_json + "}\n";
    // Not flushed to disk per subject (a thousand flushes cost more than the
    // scoring): a killed client leaves whole files; after a power loss the
    // journal may name a subject whose file is gone, and AlreadyDone then
    // has it redone.
    WriteFileAtomically(SubjectResultPath(settings_.out_dir, s.pseudonym), json, /*durable=*/false);
    journal_.Record(s.pseudonym, entry, cache);
    progress_.Finished(entry.ok);
  }

  void RecordError(size_t index, const std::string& code, const std::string& message,
                   const std::vector<std::pair<std::string, std::string>>& violations) {
    nlohmann::ordered_json error = {{"code", code}, {"message", message}};
    if (!violations.empty()) {
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (const auto& [field, description] : violations) list.push_back({{"field", field}, {"description", description}});
      error["field_violations"] = list;
    }
    WriteResult(index, "error", error.dump(), JournalEntry{false, code}, "");
  }

  // The subject's request (correlation id "item-<index>"); false after
  // recording an unreadable recording as the subject's input error.
  bool MakeItem(size_t index, v1::CohortRequest* request) {
    request->set_correlation_id("item-" + std::to_string(index));
    try {
      const CohortSubject& s = subjects_[index];
      const TextRecording recording = ReadRecordingFiles(s.files, settings_.read);
      *request->mutable_identify_system() =
          settings_.gains ? MakeIdentifyRequest(recording, settings_.identify, s.body_mass_kg, s.body_height_m)
                          : MakeIdentifyRequest(recording, settings_.identify);
      return true;
    } catch (const InputError& e) {
      {
        std::lock_guard<std::mutex> lock(mu_);
        ++input_errors_;
      }
      RecordError(index, "INVALID_INPUT", e.what(), {});
      return false;
    }
  }

  // Writes the subject's answer; false when it is to be retried
  // (UNAVAILABLE or RESOURCE_EXHAUSTED).
  bool Handle(size_t index, const v1::CohortResult& result) {
    if (result.has_identify_system()) {
      const auto cache = result.identify_system().metadata().cache();
      {
        std::lock_guard<std::mutex> lock(mu_);
        ++ok_;
        cache_hits_ += cache == v1::CACHE_STATUS_HIT;
      }
      WriteResult(index, "response", ToJson(result.identify_system()), JournalEntry{true, ""},
                  cache == v1::CACHE_STATUS_HIT ? "hit" : cache == v1::CACHE_STATUS_MISS ? "miss" : "");
      return true;
    }
    if (result.has_error() && Retryable(result.error().code())) return false;
    CallStatus status;
    status.code = result.has_error() ? CodeName(result.error().code()) : "INTERNAL";
    status.message = result.has_error() ? result.error().message() : "empty result";
    if (result.has_error()) {
      grpc::Status wrapped(static_cast<grpc::StatusCode>(result.error().code()), "",
                           result.error().SerializeAsString());
      status.field_violations = Convert(wrapped).field_violations;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++server_errors_;
    }
    RecordError(index, status.code, status.message, status.field_violations);
    return true;
  }

  // Unanswered items back to the queue; the error of the call, if any.
  void EndCall(const CallStatus& status, const std::vector<size_t>& again, std::string* error) {
    queue_.Return(again);
    if (!status.ok) {
      *error = status.code + ": " + status.message;
      std::lock_guard<std::mutex> lock(mu_);
      last_error_ = *error;
    } else if (!again.empty()) {
      *error = "some items were answered UNAVAILABLE or RESOURCE_EXHAUSTED";
    }
  }

  // REST when the worker has a REST client (one connection per worker).
  size_t CallOnce(RestCohortClient* rest, std::string* error) {
    return rest == nullptr ? StreamOnce(error) : PostBatch(*rest, error);
  }

  // One POST /v1:scoreCohort of up to window / streams items; returns the
  // number of items settled for good (answered, or unreadable and
  // recorded); items answered UNAVAILABLE or RESOURCE_EXHAUSTED go back.
  size_t PostBatch(RestCohortClient& client, std::string* error) {
    const size_t batch = static_cast<size_t>(std::max(1, settings_.window / std::max(1, settings_.streams)));
    std::vector<v1::CohortRequest> items;
    std::map<std::string, size_t> sent;
    size_t settled = 0, index = 0;
    while (items.size() < batch && queue_.Take(&index)) {
      v1::CohortRequest request;
      if (!MakeItem(index, &request)) {
        ++settled;
        continue;
      }
      sent[request.correlation_id()] = index;
      items.push_back(std::move(request));
    }
    if (items.empty()) return settled;
    std::vector<v1::CohortResult> results;
    const CallStatus status = client.Score(items, &results);
    std::vector<size_t> again;
    for (const v1::CohortResult& result : results) {
      const auto it = sent.find(result.correlation_id());
      if (it == sent.end()) continue;  // e.g. a line the server could not read
      if (Handle(it->second, result)) {
        ++settled;
      } else {
        again.push_back(it->second);
      }
      sent.erase(it);
    }
    for (const auto& [id, i] : sent) again.push_back(i);
    EndCall(status, again, error);
    return settled;
  }

  // One ScoreCohort call; returns the number of items answered for good (a
  // retry answer is not progress, so the back-off grows). `error` is
  // set when the stream broke (its unanswered items are back in the queue).
  size_t StreamOnce(std::string* error) {
    grpc::ClientContext context;
    PrepareGrpcContext(settings_.connection, settings_.stream_timeout_s, &context);
    std::unique_ptr<Stream> stream = stub_->ScoreCohort(&context);
    const int window = std::max(1, settings_.window / std::max(1, settings_.streams));

    std::mutex mu;
    std::condition_variable slot_free;
    int in_flight = 0;
    bool stop = false;
    std::map<std::string, size_t> sent;
    std::vector<size_t> again;

    std::thread writer([&] {
      size_t index = 0;
      for (;;) {
        {
          std::unique_lock<std::mutex> lock(mu);
          slot_free.wait(lock, [&] { return in_flight < window || stop; });
          if (stop) break;
        }
        if (!queue_.Take(&index)) break;
        v1::CohortRequest request;
        if (!MakeItem(index, &request)) continue;
        {
          std::lock_guard<std::mutex> lock(mu);
          sent[request.correlation_id()] = index;
          ++in_flight;
        }
        if (!stream->Write(request)) break;  // broken; Finish says why
      }
      stream->WritesDone();
    });

    size_t answered = 0;
    v1::CohortResult result;
    while (stream->Read(&result)) {
      size_t index = 0;
      {
        std::lock_guard<std::mutex> lock(mu);
        const auto it = sent.find(result.correlation_id());
        if (it == sent.end()) continue;
        index = it->second;
        sent.erase(it);
        --in_flight;
      }
      slot_free.notify_all();
      if (Handle(index, result)) {
        ++answered;  // progress only for good: a retry answer is none
      } else {
        std::lock_guard<std::mutex> lock(mu);
        again.push_back(index);
      }
    }
    {
      std::lock_guard<std::mutex> lock(mu);
      stop = true;
    }
    slot_free.notify_all();
    writer.join();
    const CallStatus status = Convert(stream->Finish());
    for (const auto& [id, index] : sent) again.push_back(index);
    EndCall(status, again, error);
    return answered;
  }

  const std::vector<CohortSubject>& subjects_;
  const CohortSettings& settings_;
  Journal& journal_;
  Progress& progress_;
  WorkQueue queue_;
  std::unique_ptr<v1::BalanceService::Stub> stub_;
  std::mutex mu_;
  size_t ok_ = 0, input_errors_ = 0, server_errors_ = 0, cache_hits_ = 0;
  std::string last_error_;
};

}  // namespace

std::string SubjectResultPath(const std::string& out_dir, const std::string& pseudonym) {
  return out_dir + "/subjects/" + pseudonym + ".json";
}

bool AlreadyDone(const Journal& journal, const std::string& out_dir, const std::string& pseudonym,
                 bool keep_errors) {
  const auto it = journal.entries().find(pseudonym);
  return it != journal.entries().end() && (it->second.ok || keep_errors) &&
         ::access(SubjectResultPath(out_dir, pseudonym).c_str(), R_OK) == 0;
}

CohortOutcome RunCohort(const std::vector<CohortSubject>& subjects, const CohortSettings& settings,
                        Journal& journal, bool keep_errors, Progress& progress) {
  CohortOutcome outcome;
  outcome.total = subjects.size();
  std::deque<size_t> pending;
  for (size_t i = 0; i < subjects.size(); ++i) {
    if (AlreadyDone(journal, settings.out_dir, subjects[i].pseudonym, keep_errors)) {
      ++outcome.skipped;
    } else {
      pending.push_back(i);
    }
  }
  if (pending.empty()) return outcome;
  CohortRun run(subjects, settings, journal, progress, std::move(pending));
  run.Run(&outcome);
  return outcome;
}

}  // namespace balance::clients
