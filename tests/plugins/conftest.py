"""The example plugin's own tests run where the plugin is installed (tests/test_plugin_install.py),
not in antbench's suite, where it is not."""

collect_ignore = ["antbench_example_plugin"]
