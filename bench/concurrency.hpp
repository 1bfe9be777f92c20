// vkrot_bench --concurrency: many callers on one Engine (threads x small or medium calls, and
// async pipelining of large calls), printed as its own table.
#pragma once

namespace bench {

// Runs the rows and prints them; `quick`: a smoke test (short runs). Returns 0.
int runConcurrency(bool quick);

}  // namespace bench
