# One library per concept, dependencies one way:
# problem <- solver <- search <- continuation <- io.
add_subdirectory(problem)
add_subdirectory(solver)
add_subdirectory(search)
add_subdirectory(continuation)
add_subdirectory(io)
