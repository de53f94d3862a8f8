add_library(kinedex_sim INTERFACE)
