# One library per concept, dependencies one way:
# problem <- solver <- analysis, continuation <- search <- io.
add_subdirectory(problem)
add_subdirectory(solver)
add_subdirectory(analysis)
add_subdirectory(continuation)
add_subdirectory(search)
add_subdirectory(io)
