# landkit_learn: the data side of the learned warm start (the dataset file and its
# normalization statistics). Uses only toolkit/common; no LibTorch here, and nothing of
# solvers/ (the plan-vector metadata is an opaque JSON object to this library).
add_library(landkit_learn STATIC
  dataset.cc
)
target_link_libraries(landkit_learn PUBLIC landkit_common)
include(torch.cmake)  # the network side: LibTorch training, weights-file writer
