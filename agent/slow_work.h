#pragma once
// The agent's thread for what may take seconds before it can be answered: a survey (it reads the
// whole volume) and a frame's scene (opening a compressed volume decodes it). Run on the socket
// thread, either would stop the heartbeats and get the agent taken for lost. Items run in the
// order posted; each returns its answer, which the socket thread runs (it alone owns the socket)
// after a message on an inproc socket has woken its poll.
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

namespace bc {

class SlowWork {
 public:
  using Answer = std::function<void()>;
  using Work = std::function<Answer()>;

  SlowWork(zmq::context_t& context, std::string wake_endpoint);
  ~SlowWork();  // drops what has not started and waits for what has
  SlowWork(const SlowWork&) = delete;
  SlowWork& operator=(const SlowWork&) = delete;

  // Queues `work`. A queued item of the same non-empty `kind` that has not started is dropped:
  // only the newest scene matters, and a peer cannot pile up work faster than it runs.
  void post(std::string kind, Work work);
  // The answers of the items finished since the last call, in order.
  std::vector<Answer> take_answers();

 private:
  void run(zmq::context_t& context);

  std::string wake_endpoint_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<std::string, Work>> queue_;
  std::vector<Answer> answers_;
  bool stop_ = false;
  std::jthread thread_;  // last: started once the rest exists
};

}  // namespace bc
