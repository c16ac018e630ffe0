// What `hilnet run` writes into (docs/security.md, "Files a run makes"): a
// run directory that only its user can change. A new --out is made 0700; an
// existing one must be a directory this user owns that neither group nor
// others may write, holding only this user's own entries and no links, and
// is then made 0700. Inside such a directory nobody
// else can create, replace or link an entry, so the run's files, keys and
// configuration are the run's own however they are opened. Anything else is
// refused in one line, before anything is written.
#pragma once

#include <string>

namespace hilnet {

// The run directory's canonical path; throws ConfigError naming --out.
std::string take_private_run_dir(const std::string& out);

}  // namespace hilnet
