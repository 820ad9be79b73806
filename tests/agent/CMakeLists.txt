# Unit specifications of the agent's pieces in one executable (they share the link of
# fisherkit::agent), the training loop in another, and the ngdqn command in a third.
fisherkit_add_test(NAME agent_unit
  SOURCES test_replay_memory.cpp test_exploration.cpp test_adam.cpp test_huber.cpp
          test_damping.cpp test_config.cpp test_episode_log.cpp test_progress.cpp
  LIBS fisherkit::agent)
fisherkit_add_test(NAME agent_trainer SOURCES test_trainer.cpp test_seed_draws.cpp
  LIBS fisherkit::agent fisherkit::random)
# Replaces global operator new and malloc: an executable of its own.
fisherkit_add_test(NAME agent_allocations SOURCES test_trainer_allocations.cpp
  LIBS fisherkit::agent)
# Corrupt checkpoints; counts and limits operator new (allocation_counter.hpp): its own executable.
fisherkit_add_test(NAME agent_checkpoints SOURCES test_checkpoint_corruption.cpp
  LIBS fisherkit::agent)
fisherkit_add_test(NAME agent_cli SOURCES test_ngdqn_cli.cpp LIBS fisherkit::agent)
add_dependencies(agent_cli ngdqn)
