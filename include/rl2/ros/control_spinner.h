/// @file control_spinner.h
/// @brief The threads that serve a control-path nodelet's own callback queue (the local
/// planner's and its tf listener's, the command limiter's), at real-time priority where the
/// system allows it.
///
/// On a 2-core robot computer the scan that a command answers arrives at the localizer,
/// the costmap and the local planner at once; at equal priority the planner's thread
/// waits behind their scan updates (docs/studies/latency.md, session 36). With `realtime_priority` > 0 each thread runs at
/// SCHED_FIFO of that priority, so that it preempts every normal thread when a scan or a
/// command comes; the callbacks it runs are bounded (a few ms per scan) and sleep on the
/// queue otherwise. Without the privilege (CAP_SYS_NICE, or `ulimit -r` / an rtprio entry in
/// /etc/security/limits.conf) it warns once, naming what is missing, and runs at normal
/// priority.
#pragma once

#include <ros/callback_queue.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

namespace rl2 {
namespace ros_glue {

/// The control path's default SCHED_FIFO priority (1..99; 0: normal scheduling). Below the
/// kernel's own threads (50) and ros_control's usual 90s.
constexpr int kDefaultRealtimePriority = 10;

class ControlSpinner {
 public:
  /// Starts `threads` threads serving `queue` (which must outlive this object), named `name`
  /// (at most 15 characters shown), at SCHED_FIFO `realtime_priority` (0: normal). Throws
  /// std::invalid_argument for a priority outside 0..99 or no threads.
  ControlSpinner(ros::CallbackQueue* queue, int threads, const std::string& name, int realtime_priority);
  ~ControlSpinner();  ///< stops and joins the threads (a callback in progress finishes)
  ControlSpinner(const ControlSpinner&) = delete;
  ControlSpinner& operator=(const ControlSpinner&) = delete;

  /// The priority the threads got: realtime_priority, or 0 when the system refused it.
  int priority() const { return granted_.load(); }
  /// "SCHED_FIFO <priority>" or "normal priority", for the nodes' start-up line.
  std::string describe() const;

 private:
  void run(int index);

  ros::CallbackQueue* queue_;
  std::string name_;
  int wanted_;
  std::atomic<bool> stop_{false};
  std::atomic<int> granted_;
  std::atomic<bool> warned_{false};
  std::atomic<int> started_{0};  // threads past their priority request
  std::vector<std::thread> threads_;
};

}  // namespace ros_glue
}  // namespace rl2
