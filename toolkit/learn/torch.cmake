# The network side of the learned warm start (included from CMakeLists.txt; the data side,
# landkit_learn, is defined there).
#
# landkit_learn_train (no LibTorch): the weights-file writer (mlp_export), the training config
#   and the split by condition (train_config), and the loader of the training plugin
#   (train_plugin). The `landkit` binary links this.
# landkit_learn_torch (LibTorch): TrainWarmStart and the module conversions (train_warmstart,
#   torch_mlp). Tests link it directly.
# landkit_torch_train (MODULE liblandkit_torch_train.so): landkit_learn_torch behind one C
#   symbol, dlopen'ed by `landkit train-warmstart` only, so that no other command pays the
#   start-up cost of libtorch_cpu (train_plugin.h).
# Everything that goes into the plugin is position-independent, landkit_common included.

# Debian 12's libtorch-dev 1.13.1 reports version 1.13.0: ask for no version. GLOBAL: torch's
# imported targets (torch, torch_cpu, c10, ...) are used by the tests and benchmarks in other
# directories too.
set(CMAKE_FIND_PACKAGE_TARGETS_GLOBAL ON)
find_package(Torch REQUIRED)
unset(CMAKE_FIND_PACKAGE_TARGETS_GLOBAL)

add_library(landkit_learn_train STATIC mlp_export.cc train_config.cc train_plugin.cc)
target_link_libraries(landkit_learn_train PUBLIC landkit_learn landkit_common PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(landkit_learn_train landkit_common landkit_learn PROPERTIES
                      POSITION_INDEPENDENT_CODE ON)

add_library(landkit_learn_torch STATIC train_warmstart.cc torch_mlp.cc)
# torch's include directories are an imported target's, hence SYSTEM (no -Werror on its
# headers); its interface adds -D_GLIBCXX_USE_CXX11_ABI=1, the ABI Debian's build uses.
target_link_libraries(landkit_learn_torch PUBLIC landkit_learn_train torch)
set_target_properties(landkit_learn_torch PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(landkit_torch_train MODULE train_plugin_entry.cc)
target_link_libraries(landkit_torch_train PRIVATE landkit_learn_torch)
set_target_properties(landkit_torch_train PROPERTIES OUTPUT_NAME landkit_torch_train
                      CXX_VISIBILITY_PRESET hidden)
