// Engine's rotation-maths operations of this group: arguments validated, then run as Dispatches
// through Engine::Impl (engine_impl.hpp), synchronously or on the async queue.
#include "engine/engine_impl.hpp"

namespace vkrot {}  // namespace vkrot
