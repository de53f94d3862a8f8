# Seeds for the fuzz harnesses, made with the kinedex command into OUT (the build tree):
#   cmake -DKINEDEX=<kinedex> -DOUT=<dir> -P make_seeds.cmake
file(MAKE_DIRECTORY ${OUT}/amc ${OUT}/index ${OUT}/pattern ${OUT}/work)
set(work ${OUT}/work)
execute_process(COMMAND ${KINEDEX} sim -o ${work}/s.bvh --seconds 4 --seed 7 RESULT_VARIABLE r1 OUTPUT_QUIET)
execute_process(COMMAND ${KINEDEX} sim -o ${work}/s.amc --seconds 2 --seed 7 RESULT_VARIABLE r2 OUTPUT_QUIET)
execute_process(COMMAND ${KINEDEX} index -o ${OUT}/index/s.kdx ${work}/s.bvh RESULT_VARIABLE r3 OUTPUT_QUIET)
execute_process(COMMAND ${KINEDEX} learn -o ${OUT}/pattern/t.json --name t ${work}/s.bvh@0:90 RESULT_VARIABLE r4
                OUTPUT_QUIET)
execute_process(COMMAND ${KINEDEX} learn --kind segments --set lower -o ${OUT}/pattern/s.json --name s
                        ${work}/s.bvh@0:240 RESULT_VARIABLE r5 OUTPUT_QUIET)
foreach(r r1 r2 r3 r4 r5)
  if(NOT ${${r}} EQUAL 0)
    message(FATAL_ERROR "making the fuzz seeds failed (${r})")
  endif()
endforeach()
file(GLOB asf ${work}/*.asf)
file(READ ${asf} asf_text)
file(READ ${work}/s.amc amc_text)
file(WRITE ${OUT}/amc/s.txt "${asf_text}\n#%AMC\n${amc_text}")
message(STATUS "fuzz seeds in ${OUT}")
