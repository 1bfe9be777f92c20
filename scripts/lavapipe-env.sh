# Sourced, not run (". scripts/lavapipe-env.sh"): pins the Vulkan loader to Mesa's lavapipe, the
# software device, even on a machine that also has a GPU, and gives lavapipe one thread per core.
# scripts/test.sh sources it when VKROT_LAVAPIPE=1; docs/headless-ci.md explains each line.
lvp_icd=
for f in /usr/share/vulkan/icd.d/lvp_icd.*.json; do
  if [[ -e $f ]]; then lvp_icd=$f; break; fi
done
if [[ -z $lvp_icd ]]; then
  echo "lavapipe-env: no lavapipe driver manifest in /usr/share/vulkan/icd.d (Debian package mesa-vulkan-drivers)" >&2
  return 1
fi
export VK_DRIVER_FILES=$lvp_icd   # Vulkan loader 1.3.207 and later (Debian 12: 1.3.239)
export VK_ICD_FILENAMES=$lvp_icd  # the older loaders' name for the same
export LP_NUM_THREADS=${LP_NUM_THREADS:-$(nproc)}
unset lvp_icd f
