#!/usr/bin/env python3
"""Writes tests/fixtures/analyses.xls, the legacy Excel (BIFF8) workbook of the spreadsheet
tests (tests/it/input_spreadsheets.rs), which nothing in Rust writes. Its two sheets hold the
same tables as the test's TABLE and RATIOS: synthetic numbers, nothing measured.

    python3 -m venv /tmp/xlwt && /tmp/xlwt/bin/pip install xlwt==1.3.0
    /tmp/xlwt/bin/python scripts/make-xls-fixture.py
"""
import os

import xlwt

TABLE = [
    ["Sample", "TiO2", "Al2O3", "Cr2O3", "FeO", "MnO", "MgO"],
    ["SP-1", "0.733", "12.093", "40.875", "35.569", "0.321", "7.946"],
    ["SP-2", "0.817", "13.066", "43.394", "34.298", "0.228", "6.234"],
    ["SP-3", "0.623", "9.894", "42.651", "37.969", "0.298", "6.176"],
    ["", "", "", "", "", "", ""],
    ["SP-5", "0.878", "11.399", "37.298", "41.127", "0.175", "6.665"],
    ["SP-6", "0.51", "n.a.x", "40.1", "36.2", "0.3", "7.1"],
    ["SP-7", "0.6", "14.2", "39.9", "33.1", "0.25", "8.3"],
]
RATIOS = [["Cr#", "Fe3#", "Mg#"], ["0.5", "0.1", "0.5"]]


def number(cell):
    try:
        return float(cell)
    except ValueError:
        return None


book = xlwt.Workbook()
for name, table in [("Analyses", TABLE), ("Ratios", RATIOS)]:
    sheet = book.add_sheet(name)
    for r, row in enumerate(table):
        for c, cell in enumerate(row):
            if cell == "":
                continue
            value = number(cell)
            sheet.write(r, c, cell if value is None else value)
here = os.path.dirname(os.path.abspath(__file__))
book.save(os.path.join(here, "..", "tests", "fixtures", "analyses.xls"))
