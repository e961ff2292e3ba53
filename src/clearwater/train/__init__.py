"""Training the learned method (``clearwater train``, ``make train``); needs PyTorch
(``pip install clearwater[train]``).

:mod:`~clearwater.train.data` builds the examples (pairs, and renders through water),
:mod:`~clearwater.train.model` is the network in PyTorch, :mod:`~clearwater.train.fit`
the loop, and :mod:`~clearwater.train.recipe` one whole run to a weights file.
"""
