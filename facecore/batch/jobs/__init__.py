"""The batch jobs: one module per kind, each with ``plan(spec) -> [Item]``, ``shared(spec) ->
dict`` (the large inputs, scattered to the workers once) and ``run(item, shared, output) -> dict``
(one item: writes its outputs atomically, returns their paths, a thumbnail and its figures)."""
