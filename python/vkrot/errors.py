"""The exceptions of vkrot's array API and file jobs (the extension vkrot._core raises them).

Every one is a `vkrot.Error`; each also derives from the built-in exception Python users expect
for that kind of failure, so `except ValueError` keeps working:

    Error                    base class; .kind names the engine's error kind
    InvalidArgumentError     ValueError: a value was rejected before any work was done
    InputError               ValueError: malformed data (a file's line or byte offset is named)
    NoDeviceError            RuntimeError: no usable Vulkan driver or device
    VulkanError              RuntimeError: a Vulkan call failed (.vk_result is its VkResult)
    IoError                  OSError: reading or writing a file failed
"""

__all__ = ["Error", "InvalidArgumentError", "InputError", "NoDeviceError", "VulkanError",
           "IoError"]


class Error(Exception):
    """Base class of every error vkrot's engine and file jobs raise."""

    kind = "error"

    def __init__(self, message, vk_result=0):
        super().__init__(message)
        self.vk_result = vk_result


class InvalidArgumentError(Error, ValueError):
    """A caller's value was rejected before any work was done (shape, dtype, zero quaternion)."""

    kind = "invalid_argument"


class InputError(Error, ValueError):
    """Malformed input data; the message names the file and the line or byte offset."""

    kind = "input"


class NoDeviceError(Error, RuntimeError):
    """No usable Vulkan driver or device (the message says why)."""

    kind = "no_device"


class VulkanError(Error, RuntimeError):
    """A Vulkan call failed; vk_result is its VkResult."""

    kind = "vulkan"


class IoError(Error, OSError):
    """Reading or writing a file failed (the message names the file and the OS error)."""

    kind = "io"
