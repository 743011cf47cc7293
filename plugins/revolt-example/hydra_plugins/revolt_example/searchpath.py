"""Adds revolt-example's configs to Hydra's search path (``reasoner=example_random``)."""
from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin


class RevoltExampleSearchPathPlugin(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        search_path.append(provider="revolt-example", path="pkg://revolt_example.conf")
