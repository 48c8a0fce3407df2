# The lines of a landslide example's output that two runs of the same scene must share, for the
# CTest scripts restart_check.cmake and ranks_check.cmake (include()d): frames=<n> (without the
# path), the masses, the replaced elements and broken bonds, and the closing line.
function(summary text result)
  string(REGEX MATCH "frames=[0-9]+" frames "${text}")
  string(REGEX MATCH "mass_initial=[^\n]*" mass "${text}")
  string(REGEX MATCH "replaced_elements=[^\n]*" counts "${text}")
  string(REGEX MATCH "[^\n]*\n$" last "${text}")
  set(${result} "${frames}\n${mass}\n${counts}\n${last}" PARENT_SCOPE)
endfunction()
