#pragma once
/// Starting this program again as a child (`dem run ...` for dem sweep and dem bench demos).
#include <sys/types.h>

#include <string>
#include <vector>

namespace dem::app {

/// Starts /proc/self/exe with `args` (args[0] is its name) with stdin from /dev/null and stdout
/// and stderr appended to `log`, no signal blocked and SIGINT and SIGTERM at their default
/// action (whatever the parent blocks or ignores). Returns the child's pid; throws dem::Error
/// naming `what` when it cannot start.
pid_t spawnSelf(const std::vector<std::string>& args, const std::string& log, const std::string& what);

/// Waits for child `pid` (again when a signal interrupts the wait) and returns its waitpid
/// status; throws dem::Error naming `what` when it cannot be waited for (SIGCHLD ignored).
int waitChild(pid_t pid, const std::string& what);

}  // namespace dem::app
